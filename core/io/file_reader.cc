#include "core/io/file_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstring>
#include <utility>

#include "core/io/io_errors.h"

namespace pcm::io_internal {

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    Reset();
    fd_ = other.Release();
  }
  return *this;
}

int UniqueFd::Release() { return std::exchange(fd_, -1); }

int UniqueFd::Reset() {
  if (fd_ < 0) return 0;
  int result = ::close(std::exchange(fd_, -1));
  return result == 0 ? 0 : errno;
}

Result<std::unique_ptr<FileReader>> FileReader::Open(const std::string& path) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!fd.valid()) return ErrnoError(path, "cannot open for reading", errno);
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) return ErrnoError(path, "cannot stat", errno);
  if (S_ISDIR(st.st_mode)) return ErrnoError(path, "cannot read", EISDIR);
  std::optional<uint64_t> size;
  if (S_ISREG(st.st_mode)) {
    size = static_cast<uint64_t>(st.st_size);
    ::posix_fadvise(fd.get(), 0, 0, POSIX_FADV_SEQUENTIAL);
  }
  return std::unique_ptr<FileReader>(new FileReader(path, std::move(fd), size));
}

FileReader::FileReader(std::string path, UniqueFd fd, std::optional<uint64_t> size)
    : path_(std::move(path)),
      fd_(std::move(fd)),
      size_(size),
      buffer_(std::make_unique_for_overwrite<uint8_t[]>(kBufferSize)),
      capacity_(kBufferSize) {}

size_t FileReader::ReserveBound(uint64_t declared, uint64_t min_record) const {
  const uint64_t could_hold = size_.has_value()
                                  ? RemainingBound() / std::max<uint64_t>(min_record, 1) + 1
                                  : kUnsizedReserve;
  return static_cast<size_t>(std::min(declared, could_hold));
}

Status FileReader::Fill(size_t n) {
  if (available() >= n || eof_) return Status::Ok();
  if (n > capacity_) {
    auto bigger = std::make_unique_for_overwrite<uint8_t[]>(n);
    std::memcpy(bigger.get(), data(), available());
    buffer_ = std::move(bigger);
    capacity_ = n;
    end_ -= begin_;
    begin_ = 0;
  } else if (begin_ + n > capacity_) {
    std::memmove(buffer_.get(), data(), available());
    end_ -= begin_;
    begin_ = 0;
  }
  while (available() < n) {
    ssize_t got = ::read(fd_.get(), buffer_.get() + end_, capacity_ - end_);
    if (got < 0) {
      if (errno == EINTR) continue;
      return ErrnoError(path_, "read error at byte " + std::to_string(read_offset_), errno);
    }
    if (got == 0) {
      eof_ = true;
      break;
    }
    end_ += static_cast<size_t>(got);
    read_offset_ += static_cast<uint64_t>(got);
  }
  return Status::Ok();
}

void FileReader::Consume(size_t n) {
  assert(n <= available());
  begin_ += n;
}

Result<bool> FileReader::AtEnd() {
  PCM_RETURN_IF_ERROR(Fill(1));
  return available() == 0;
}

Result<std::optional<std::string_view>> FileReader::ReadLine() {
  size_t scanned = 0;
  for (;;) {
    const char* start = reinterpret_cast<const char*>(data());
    size_t avail = available();
    const void* newline = std::memchr(start + scanned, '\n', avail - scanned);
    size_t length = newline != nullptr ? static_cast<const char*>(newline) - start : avail;
    if (newline == nullptr && !eof_) {
      if (avail >= kMaxLineLength) {
        return LineError(path_, line_number_ + 1,
                         "line longer than " + std::to_string(kMaxLineLength) +
                             " bytes (is this a binary file?)");
      }
      scanned = avail;
      PCM_RETURN_IF_ERROR(Fill(avail + 1));
      continue;
    }
    if (length == 0 && newline == nullptr) return std::optional<std::string_view>();
    Consume(newline != nullptr ? length + 1 : length);
    ++line_number_;
    std::string_view line(start, length);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return std::optional<std::string_view>(line);
  }
}

Result<uint64_t> FileReader::Skip(uint64_t n) {
  uint64_t skipped = 0;
  while (skipped < n) {
    if (available() == 0) {
      PCM_RETURN_IF_ERROR(Fill(1));
      if (available() == 0) break;
    }
    size_t step = static_cast<size_t>(std::min<uint64_t>(n - skipped, available()));
    Consume(step);
    skipped += step;
  }
  return skipped;
}

}  // namespace pcm::io_internal
