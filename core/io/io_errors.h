// Private to core/io: the message shapes every reader and writer uses, so errors always start
// with the file path and then the line (text) or byte offset (binary).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/base/status.h"

namespace pcm::io_internal {

// INVALID_ARGUMENT "path: message".
Status FileError(const std::string& path, const std::string& message);
// INVALID_ARGUMENT "path:line: message" (line is 1-based).
Status LineError(const std::string& path, uint64_t line, const std::string& message);
// INVALID_ARGUMENT "path: byte offset: message" (offset from the start of the file).
Status ByteError(const std::string& path, uint64_t offset, const std::string& message);

// The status for a failed system call on `path`: "path: <what>: <strerror>", with the code
// chosen from errno as Abseil does (ENOENT NOT_FOUND, ENOSPC RESOURCE_EXHAUSTED, ...).
Status ErrnoError(const std::string& path, const std::string& what, int error_number);

// `text` in single quotes for a message: at most 40 characters, bytes that are not printable
// ASCII shown as \xHH, so binary garbage never lands in a log verbatim.
std::string Quote(std::string_view text);

}  // namespace pcm::io_internal
