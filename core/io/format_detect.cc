#include "core/io/format_detect.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace pcm::io_internal {

namespace {

bool StartsWithWord(std::string_view text, std::string_view word) {
  if (!text.starts_with(word)) return false;
  if (text.size() == word.size()) return true;
  char next = text[word.size()];
  return next == '\n' || next == '\r' || next == ' ' || next == '\t';
}

}  // namespace

std::string LowerExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

bool HasPlyMagic(std::string_view start) {
  return start.starts_with("ply\n") || start.starts_with("ply\r\n");
}

bool HasOffMagic(std::string_view start) {
  return StartsWithWord(start, "OFF") || StartsWithWord(start, "NOFF");
}

}  // namespace pcm::io_internal
