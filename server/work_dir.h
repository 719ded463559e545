// Per-job work directories under the server's --work-dir: created when a job is admitted, removed
// when it ends, fails or is cancelled, and swept at server start.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/base/status.h"

namespace pcm::server {

class WorkDirs {
 public:
  // `root` empty: "<system temp dir>/pcm-work".
  explicit WorkDirs(const std::string& root);

  // Creates the root and removes every "job-*" entry an earlier process left in it. Other
  // entries are not touched. RESOURCE_EXHAUSTED / FAILED_PRECONDITION naming the path.
  Status Prepare();

  // A fresh "job-<id>-<pid>" directory holding "job.txt" with `description`.
  Result<std::filesystem::path> Create(uint64_t job_id, const std::string& description);
  // Removes a job's directory with everything in it; errors are ignored (swept next start).
  static void Remove(const std::filesystem::path& dir);

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

}  // namespace pcm::server
