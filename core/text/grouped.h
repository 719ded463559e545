// Numbers as people read them in reports and summaries (the CLI's and the server's).
#pragma once

#include <cstdint>
#include <string>

namespace pcm {

// 1234567 -> "1,234,567"
inline std::string Grouped(uint64_t v) {
  std::string digits = std::to_string(v), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

}  // namespace pcm
