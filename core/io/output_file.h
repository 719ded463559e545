// Private to core/io: an output file that appears under its name only when it is complete. Bytes
// go to a temporary file beside `path` (core/base/temp_output.h, mode 0644), renamed onto it by
// Commit; destroyed without a Commit, the temporary file is removed. Create first removes the
// temporary files of `path` that killed runs left. Not thread-safe.
//
// Only a regular file is replaced: what is at `path` must be nothing yet, a regular file, or a
// symbolic link to a regular file, which is written through (the temporary file goes beside the
// link's target and is renamed onto it; the link stays). Anything else there (a directory, a
// device such as /dev/null, a FIFO, a socket, a link to one of those or to nothing) is refused
// by Create, and again by Commit if it appeared meanwhile.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/base/status.h"
#include "core/io/file_reader.h"

namespace pcm::io_internal {

// The file an output at `path` replaces, as above: `path` itself, or the regular file a symbolic
// link there leads to. INVALID_ARGUMENT naming `path` and what is there when that is not a
// regular file.
Result<std::string> ResolveOutputPath(const std::string& path);

class OutputFile {
 public:
  static Result<std::unique_ptr<OutputFile>> Create(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }
  // Writes all of [data, data + size) at the end, or at `offset` when given. Failures name the
  // path and strerror (RESOURCE_EXHAUSTED for a full disk); after one, every call returns it.
  Status Write(const uint8_t* data, size_t size, std::optional<off_t> offset = std::nullopt);
  // Closes the file and renames it onto its path.
  Status Commit();
  bool committed() const { return committed_; }
  // The failure every call returns since one failed, if any.
  const std::optional<Status>& error() const { return error_; }

 private:
  OutputFile(std::string path, std::string target, std::string temp_path, UniqueFd fd)
      : path_(std::move(path)),
        target_(std::move(target)),
        temp_path_(std::move(temp_path)),
        fd_(std::move(fd)) {}
  Status Fail(Status status) {
    error_ = status;
    return status;
  }

  std::string path_;
  std::string target_;  // what Commit renames onto: path_, or the regular file a link leads to
  std::string temp_path_;
  UniqueFd fd_;
  bool committed_ = false;
  std::optional<Status> error_;
};

}  // namespace pcm::io_internal
