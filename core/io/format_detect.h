// Private to core/io: format detection by magic bytes and by file extension.
#pragma once

#include <string>
#include <string_view>

namespace pcm::io_internal {

// The extension of `path` in lower case, with its dot (".ply"), or "".
std::string LowerExtension(const std::string& path);
// Whether the file's first bytes are a "ply" line.
bool HasPlyMagic(std::string_view start);
// Whether the file's first bytes are the word "OFF" or "NOFF".
bool HasOffMagic(std::string_view start);

}  // namespace pcm::io_internal
