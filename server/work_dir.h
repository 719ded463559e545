// Per-job work directories under the server's --work-dir: created when a job is admitted, removed
// when it ends, fails or is cancelled, and swept at server start.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>

#include "core/base/status.h"

namespace pcm::server {

// A job's directory (WorkDirs::Create), removed with everything in it when this is reset or
// destroyed, however the job ends. Move-only; empty by default.
class ScopedWorkDir {
 public:
  ScopedWorkDir() = default;
  explicit ScopedWorkDir(std::filesystem::path dir) : dir_(std::move(dir)) {}
  ScopedWorkDir(ScopedWorkDir&& other) noexcept : dir_(std::exchange(other.dir_, {})) {}
  ScopedWorkDir& operator=(ScopedWorkDir&& other) noexcept;
  ScopedWorkDir(const ScopedWorkDir&) = delete;
  ScopedWorkDir& operator=(const ScopedWorkDir&) = delete;
  ~ScopedWorkDir() { Reset(); }

  // Removes the directory now (WorkDirs::Remove); empty afterwards.
  void Reset();
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

class WorkDirs {
 public:
  // `root` empty: "<system temp dir>/pcm-work".
  explicit WorkDirs(const std::string& root);

  // Creates the root and removes the "job-<tag>-<id>" entries that gone processes of this host
  // left in it (LeftByAGoneProcess, core/pipeline/engine.h): not those of live servers, nor of
  // other hosts sharing the root. Other entries are not touched. RESOURCE_EXHAUSTED /
  // FAILED_PRECONDITION naming the path.
  Status Prepare();

  // A fresh "job-<ProcessTag()>-<id>" directory holding "job.txt" with `description`, removed
  // when the result goes.
  Result<ScopedWorkDir> Create(uint64_t job_id, const std::string& description);
  // Removes a job's directory with everything in it; errors are ignored (swept next start).
  static void Remove(const std::filesystem::path& dir);

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

}  // namespace pcm::server
