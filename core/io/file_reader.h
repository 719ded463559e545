// Private to core/io: an owned POSIX file descriptor and a buffered, incremental reader over it.
// Files are never read whole: the reader keeps one buffer (1 MiB by default) and the parsers
// decode lines or binary records in place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/base/status.h"

namespace pcm::io_internal {

// Owns a file descriptor; closes it on destruction. Move-only.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.Release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { Reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release();
  // Closes the descriptor, if any; returns close()'s errno, or 0.
  int Reset();

 private:
  int fd_ = -1;
};

// Sequential buffered reading with line and byte-offset bookkeeping. Not thread-safe.
class FileReader {
 public:
  static constexpr size_t kBufferSize = size_t{1} << 20;
  // Longest text line accepted; longer lines are an error (usually a binary file read as text).
  static constexpr size_t kMaxLineLength = kBufferSize;

  // NOT_FOUND for a missing file, FAILED_PRECONDITION for a directory, other errno codes as
  // ErrnoError maps them.
  static Result<std::unique_ptr<FileReader>> Open(const std::string& path);

  const std::string& path() const { return path_; }
  // File offset of data()[0].
  uint64_t offset() const { return read_offset_ - (end_ - begin_); }
  // Size of a regular file, from fstat at open.
  std::optional<uint64_t> size() const { return size_; }
  // Bytes left after offset() when the size is known, else UINT64_MAX. Bounds allocations
  // that would otherwise trust a count declared in a header.
  uint64_t RemainingBound() const {
    return size_.has_value() && *size_ >= offset() ? *size_ - offset() : UINT64_MAX;
  }
  // Records to allocate room for up front when a header declares `declared` records of at least
  // `min_record` bytes: no more than the rest of the file could hold, plus one (so the reader
  // goes on to report the truncation), and at most kUnsizedReserve when the size is unknown (a
  // pipe); beyond that, room grows with the records read.
  static constexpr uint64_t kUnsizedReserve = uint64_t{1} << 16;
  size_t ReserveBound(uint64_t declared, uint64_t min_record) const;

  // Makes at least `n` bytes available unless the file ends first (then available() < n).
  // Grows the buffer when n exceeds it. Invalidates pointers and views from earlier calls.
  Status Fill(size_t n);
  const uint8_t* data() const { return buffer_.get() + begin_; }
  size_t available() const { return end_ - begin_; }
  // REQUIRES: n <= available().
  void Consume(size_t n);
  // True when every byte of the file has been consumed. May read.
  Result<bool> AtEnd();

  // The next line without its "\n" or "\r\n", or nullopt at the end of the file. The view is
  // valid until the next call on this reader. The last line need not end with "\n".
  Result<std::optional<std::string_view>> ReadLine();
  // Number of the line ReadLine returned last (1-based; 0 before the first).
  uint64_t line_number() const { return line_number_; }

  // Skips up to n bytes; returns how many were skipped (fewer only at the end of the file).
  Result<uint64_t> Skip(uint64_t n);

 private:
  FileReader(std::string path, UniqueFd fd, std::optional<uint64_t> size);

  std::string path_;
  UniqueFd fd_;
  std::optional<uint64_t> size_;
  std::unique_ptr<uint8_t[]> buffer_;
  size_t capacity_ = 0;
  size_t begin_ = 0;          // first unconsumed byte
  size_t end_ = 0;            // one past the last byte read into the buffer
  uint64_t read_offset_ = 0;  // bytes read from the descriptor so far
  bool eof_ = false;
  uint64_t line_number_ = 0;
};

}  // namespace pcm::io_internal
