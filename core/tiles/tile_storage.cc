#include "core/tiles/tile_storage.h"

#include <algorithm>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace pcm {
namespace {

// Closes a descriptor on every path out.
class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

Status ErrnoStatus(const std::filesystem::path& path, const char* what, int error) {
  return Status(StatusCodeForErrno(error),
                path.string() + ": cannot " + what + ": " + std::strerror(error));
}

class LocalStorage final : public TileStorage {
 public:
  Status Append(const std::filesystem::path& path, std::span<const uint8_t> bytes) override {
    const Descriptor fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600));
    if (fd.get() < 0) return ErrnoStatus(path, "open for writing", errno);
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        return ErrnoStatus(path, "write", errno);
      }
      done += static_cast<size_t>(n);
    }
    return Status::Ok();
  }

  Result<std::vector<uint8_t>> Read(const std::filesystem::path& path) const override {
    const Descriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) {
      if (errno == ENOENT) return std::vector<uint8_t>{};
      return ErrnoStatus(path, "open for reading", errno);
    }
    struct stat info {};
    if (::fstat(fd.get(), &info) != 0) return ErrnoStatus(path, "stat", errno);
    std::vector<uint8_t> bytes(static_cast<size_t>(info.st_size));
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::read(fd.get(), bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        return ErrnoStatus(path, "read", errno);
      }
      if (n == 0) break;
      done += static_cast<size_t>(n);
    }
    bytes.resize(done);
    return bytes;
  }

  Result<std::vector<uint8_t>> ReadRange(const std::filesystem::path& path, uint64_t offset,
                                         size_t bytes) const override {
    std::vector<uint8_t> out(bytes);
    PCM_ASSIGN_OR_RETURN(const size_t done, PreadInto(path, offset, out));
    out.resize(done);
    return out;
  }

  Status ReadInto(const std::filesystem::path& path, uint64_t offset,
                  std::span<uint8_t> into) const override {  // straight into the buffer
    PCM_ASSIGN_OR_RETURN(const size_t done, PreadInto(path, offset, into));
    if (done != into.size()) {
      return DataLossError(path.string() + ": " + std::to_string(into.size()) +
                           " bytes expected at byte " + std::to_string(offset) + ", " +
                           std::to_string(done) + " there");
    }
    return Status::Ok();
  }

  void Remove(const std::filesystem::path& path) override { ::unlink(path.c_str()); }

 private:
  // Bytes read into `into` from `offset`: fewer only at the end of the file.
  static Result<size_t> PreadInto(const std::filesystem::path& path, uint64_t offset,
                                  std::span<uint8_t> into) {
    const Descriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) return ErrnoStatus(path, "open for reading", errno);
    size_t done = 0;
    while (done < into.size()) {
      const ssize_t n = ::pread(fd.get(), into.data() + done, into.size() - done,
                                static_cast<off_t>(offset + done));
      if (n < 0) {
        const int error = errno;
        if (error == EINTR) continue;
        const std::string what = "read at byte " + std::to_string(offset + done);
        return ErrnoStatus(path, what.c_str(), error);
      }
      if (n == 0) break;
      done += static_cast<size_t>(n);
    }
    return done;
  }
};

}  // namespace

Status TileStorage::ReadInto(const std::filesystem::path& path, uint64_t offset,
                             std::span<uint8_t> into) const {
  PCM_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadRange(path, offset, into.size()));
  if (bytes.size() != into.size()) {
    return DataLossError(path.string() + ": " + std::to_string(into.size()) +
                         " bytes expected at byte " + std::to_string(offset) + ", " +
                         std::to_string(bytes.size()) + " there");
  }
  std::copy(bytes.begin(), bytes.end(), into.begin());
  return Status::Ok();
}

std::unique_ptr<TileStorage> LocalTileStorage() { return std::make_unique<LocalStorage>(); }

}  // namespace pcm
