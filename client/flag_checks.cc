#include "client/flag_checks.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

namespace pcm::client {

namespace {

std::string Shortest(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

int UsageFailure(const Status& status) {
  spdlog::error("{}", status.ToString());
  return kUsageExitCode;
}

CLI::Option* AddCountOption(CLI::App& command, const std::string& name, uint64_t& count,
                            const std::string& description, uint64_t max) {
  auto parse = [max](const std::string& text) -> Result<uint64_t> {
    uint64_t value = 0;
    const char* end = text.data() + text.size();
    const auto [stop, error] = std::from_chars(text.data(), end, value);
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    if (!digits || error != std::errc() || stop != end || value < 1 || value > max) {
      return InvalidArgumentError("'" + text + "' is not a count from 1 to " + std::to_string(max));
    }
    return value;
  };
  CLI::Option* option = command.add_option_function<std::string>(
      name, [&count, parse](const std::string& text) { count = *parse(text); }, description);
  option->type_name("N");
  option->check(
      [parse](const std::string& text) -> std::string {
        const Result<uint64_t> parsed = parse(text);
        return parsed.ok() ? "" : parsed.status().message();
      },
      "COUNT");
  return option;
}

CLI::Validator AtLeast(double min, bool exclusive, const std::string& why) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, error] = std::from_chars(text.data(), end, value);
        if (error != std::errc() || stop != end) return "'" + text + "' is not a number";
        if (std::isfinite(value) && (exclusive ? value > min : value >= min)) return "";
        const std::string bound = exclusive && min == 0 ? "positive"
                                  : exclusive           ? "above " + Shortest(min)
                                                        : "at least " + Shortest(min);
        return text + " must be " + bound + ": " + why;
      },
      "", "AtLeast");
}

CLI::Validator NonEmptyPath() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "the path is empty: give a file name" : "";
      },
      "", "NonEmptyPath");
}

}  // namespace pcm::client
