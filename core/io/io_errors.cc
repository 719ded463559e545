#include "core/io/io_errors.h"

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace pcm::io_internal {

Status FileError(const std::string& path, const std::string& message) {
  return InvalidArgumentError(path + ": " + message);
}

Status LineError(const std::string& path, uint64_t line, const std::string& message) {
  return InvalidArgumentError(path + ":" + std::to_string(line) + ": " + message);
}

Status ByteError(const std::string& path, uint64_t offset, const std::string& message) {
  return InvalidArgumentError(path + ": byte " + std::to_string(offset) + ": " + message);
}

Status ErrnoError(const std::string& path, const std::string& what, int error_number) {
  std::string reason = std::error_code(error_number, std::generic_category()).message();
  return Status(StatusCodeForErrno(error_number), path + ": " + what + ": " + reason);
}

std::string Quote(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  std::string out = "'";
  for (size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out + "'";
}

}  // namespace pcm::io_internal
