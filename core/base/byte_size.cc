#include "core/base/byte_size.h"

#include <cctype>
#include <cstdio>
#include <limits>

namespace pcm {

Result<uint64_t> ParseByteSize(std::string_view text, std::string_view what) {
  auto invalid = [&](const std::string& why) {
    return InvalidArgumentError(std::string(what) + " '" + std::string(text) + "' " + why +
                                ": give bytes, or a number with K, M, G or T (e.g. 512M)");
  };
  size_t at = 0;
  uint64_t value = 0;
  while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) {
    const uint64_t digit = static_cast<uint64_t>(text[at] - '0');
    if (value > (std::numeric_limits<uint64_t>::max() - digit) / 10) return invalid("is too large");
    value = value * 10 + digit;
    ++at;
  }
  if (at == 0) return invalid("is not a size");
  std::string suffix;
  for (; at < text.size(); ++at) {
    suffix += static_cast<char>(std::toupper(static_cast<unsigned char>(text[at])));
  }
  int shift = 0;
  if (!suffix.empty() && suffix != "B") {
    switch (suffix[0]) {
      case 'K':
        shift = 10;
        break;
      case 'M':
        shift = 20;
        break;
      case 'G':
        shift = 30;
        break;
      case 'T':
        shift = 40;
        break;
      default:
        return invalid("has an unknown unit");
    }
    const std::string rest = suffix.substr(1);
    if (!(rest.empty() || rest == "B" || rest == "IB")) return invalid("has an unknown unit");
  }
  if (shift > 0 && value > (std::numeric_limits<uint64_t>::max() >> shift)) {
    return invalid("is too large");
  }
  return value << shift;
}

std::string FormatByteSize(uint64_t bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int unit = 0;
  double value = static_cast<double>(bytes);
  while (unit < 4 && value >= 1024) value /= 1024, ++unit;
  char text[32];
  if (value == static_cast<double>(static_cast<uint64_t>(value))) {
    std::snprintf(text, sizeof text, "%llu %s", static_cast<unsigned long long>(value),
                  kUnits[unit]);
  } else {
    std::snprintf(text, sizeof text, "%.1f %s", value, kUnits[unit]);
  }
  return text;
}

}  // namespace pcm
