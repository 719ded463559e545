#include "core/io/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

#include "core/io/io_errors.h"

namespace pcm::io_internal {

Result<std::unique_ptr<OutputFile>> OutputFile::Create(const std::string& path) {
  std::string temp_path = path + ".tmp-XXXXXX";
  UniqueFd fd(::mkostemp(temp_path.data(), O_CLOEXEC));
  if (!fd.valid()) return ErrnoError(path, "cannot create temporary file " + temp_path, errno);
  // mkstemp creates the file 0600; a finished cloud is an ordinary file.
  (void)::fchmod(fd.get(), 0644);
  return std::unique_ptr<OutputFile>(new OutputFile(path, std::move(temp_path), std::move(fd)));
}

OutputFile::~OutputFile() {
  if (committed_) return;
  fd_.Reset();
  ::unlink(temp_path_.c_str());
}

Status OutputFile::Write(const uint8_t* data, size_t size, std::optional<off_t> offset) {
  if (error_.has_value()) return *error_;
  size_t done = 0;
  while (done < size) {
    ssize_t n = offset.has_value()
                    ? ::pwrite(fd_.get(), data + done, size - done, *offset + off_t(done))
                    : ::write(fd_.get(), data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Fail(ErrnoError(path_, "cannot write (temporary file " + temp_path_ + ")", errno));
    }
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

Status OutputFile::Commit() {
  if (error_.has_value()) return *error_;
  if (committed_) return FailedPreconditionError(path_ + ": second Commit");
  if (int error = fd_.Reset(); error != 0) {
    return Fail(ErrnoError(path_, "cannot close (temporary file " + temp_path_ + ")", error));
  }
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    return Fail(ErrnoError(path_, "cannot rename " + temp_path_ + " onto it", errno));
  }
  committed_ = true;
  return Status::Ok();
}

}  // namespace pcm::io_internal
