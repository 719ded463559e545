#include "core/io/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "core/base/temp_output.h"
#include "core/io/io_errors.h"

namespace pcm::io_internal {

namespace {

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

Status NotARegularFile(const std::string& path, const std::string& what) {
  return InvalidArgumentError(path + ": the output exists and is " + what +
                              "; pcm writes an output as a regular file, which would replace it "
                              "(give the path of a regular file or of none)");
}

}  // namespace

Result<std::string> ResolveOutputPath(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return path;
    return ErrnoError(path, "cannot stat the output", errno);
  }
  if (S_ISREG(st.st_mode)) return path;
  if (!S_ISLNK(st.st_mode)) return NotARegularFile(path, KindOf(st.st_mode));
  struct stat target;
  if (::stat(path.c_str(), &target) != 0) {
    if (errno == ENOENT) return NotARegularFile(path, "a symbolic link to nothing");
    return ErrnoError(path, "cannot stat the output's link target", errno);
  }
  if (!S_ISREG(target.st_mode)) {
    return NotARegularFile(path, std::string("a symbolic link to ") + KindOf(target.st_mode));
  }
  std::unique_ptr<char, decltype(&std::free)> resolved(::realpath(path.c_str(), nullptr),
                                                       &std::free);
  if (resolved == nullptr) return ErrnoError(path, "cannot resolve the output's link", errno);
  return std::string(resolved.get());
}

Result<std::unique_ptr<OutputFile>> OutputFile::Create(const std::string& path) {
  PCM_ASSIGN_OR_RETURN(std::string target, ResolveOutputPath(path));
  SweepTempOutputs(target);
  std::string temp_path = TempOutputPattern(target);
  UniqueFd fd(::mkostemp(temp_path.data(), O_CLOEXEC));
  if (!fd.valid()) return ErrnoError(path, "cannot create temporary file " + temp_path, errno);
  // mkstemp creates the file 0600; a finished cloud is an ordinary file.
  (void)::fchmod(fd.get(), 0644);
  return std::unique_ptr<OutputFile>(
      new OutputFile(path, std::move(target), std::move(temp_path), std::move(fd)));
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
  // What is there now, in case it changed since Create.
  if (struct stat st; ::lstat(target_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    return Fail(NotARegularFile(target_, KindOf(st.st_mode)));
  }
  if (::rename(temp_path_.c_str(), target_.c_str()) != 0) {
    return Fail(ErrnoError(path_, "cannot rename " + temp_path_ + " onto it", errno));
  }
  committed_ = true;
  return Status::Ok();
}

}  // namespace pcm::io_internal
