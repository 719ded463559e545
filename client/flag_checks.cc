#include "client/flag_checks.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>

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

namespace {

// `text` as a whole number from min to max, or an error saying what it is not (`what`).
Result<uint64_t> ParseWhole(const std::string& text, uint64_t min, uint64_t max,
                            const std::string& what) {
  uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || error != std::errc() || stop != end || value < min || value > max) {
    return InvalidArgumentError("'" + text + "' is not " + what + " from " + std::to_string(min) +
                                " to " + std::to_string(max));
  }
  return value;
}

CLI::Option* AddParsedOption(CLI::App& command, const std::string& name, uint64_t& value,
                             const std::string& description,
                             std::function<Result<uint64_t>(const std::string&)> parse,
                             const std::string& type, const std::string& check) {
  CLI::Option* option = command.add_option_function<std::string>(
      name, [&value, parse](const std::string& text) { value = *parse(text); }, description);
  option->type_name(type);
  option->check(
      [parse](const std::string& text) -> std::string {
        const Result<uint64_t> parsed = parse(text);
        return parsed.ok() ? "" : parsed.status().message();
      },
      check);
  return option;
}

}  // namespace

CLI::Option* AddCountOption(CLI::App& command, const std::string& name, uint64_t& count,
                            const std::string& description, uint64_t max) {
  return AddParsedOption(
      command, name, count, description,
      [max](const std::string& text) { return ParseWhole(text, 1, max, "a count"); }, "N", "COUNT");
}

CLI::Option* AddWholeOption(CLI::App& command, const std::string& name, uint64_t& value,
                            const std::string& description, uint64_t min, uint64_t max) {
  return AddParsedOption(
      command, name, value, description,
      [min, max](const std::string& text) { return ParseWhole(text, min, max, "a whole number"); },
      "N", "WHOLE");
}

CLI::Option* AddThreadsOption(CLI::App& command, int& threads, const std::string& description) {
  return command.add_option("--threads", threads, description)
      ->check(CLI::Range(0, kMaxThreads))
      ->capture_default_str();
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
