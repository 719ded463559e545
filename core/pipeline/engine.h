// The tiled engine's settings, shared by every job (docs/architecture.md "One job, end to end"):
// how much memory a job may hold, and where its temporary files go.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/base/process_tag.h"
#include "core/base/status.h"
#include "core/tiles/tile_storage.h"

namespace pcm {

inline constexpr uint64_t kDefaultMemoryLimit = uint64_t{1} << 30;  // 1 GiB

struct EngineOptions {
  // Resident memory the job may hold, in bytes (the CLI's --memory-limit; a server job's share of
  // the server's). It sets how many points a tile holds and how many tiles are in flight: a cloud
  // whose working set fits is one tile, processed in memory; a larger one goes through tiles on
  // disk. Default 1 GiB; at least 64 MiB.
  uint64_t memory_limit = kDefaultMemoryLimit;
  // Where the job makes its own directory ("pcm-<host>-<pid>-XXXXXX", removed when the job ends
  // however it ends). Empty: the system's temporary directory ($TMPDIR, else /tmp).
  std::filesystem::path work_dir;
  // The file system for the job's files; null: the local one. Tests inject faults through it.
  TileStorage* storage = nullptr;
  // Points a tile holds; 0 derives it from memory_limit. For tests that need many tiles.
  uint64_t tile_budget = 0;
  // The most points the job may write (a server's --max-output-points-per-job): a job asking for
  // more is RESOURCE_EXHAUSTED before it reads a point when its input declares a count, else once
  // the input is read, before any output. 0: no limit.
  uint64_t max_output_points = 0;
};

// INVALID_ARGUMENT naming the option.
Status ValidateEngineOptions(const EngineOptions& options);

// RESOURCE_EXHAUSTED when an output of `points` is beyond options.max_output_points.
Status CheckOutputLimit(const EngineOptions& options, uint64_t points);

// How a job spends its memory limit (MemoryPlanFor).
struct MemoryPlan {
  uint64_t in_memory_points = 0;  // a cloud up to this size is one tile, processed in memory
  uint64_t tile_budget = 0;       // else: points a tile holds
  size_t tiles_in_flight = 1;     // tiles held at once
  size_t distribute_buffer_bytes = 0;
};

// The plan for a job of about `points` points (0 when unknown) on `threads` threads (0: all
// cores), from the memory a tile's point costs in flight and what the job holds per point of the
// whole cloud.
MemoryPlan MemoryPlanFor(const EngineOptions& options, uint64_t points, int threads);

// The plan for a refine job asking for about `target_points` (0 when not known yet): an output
// up to in_memory_points is refined whole in memory; a larger one round by round in tiles of
// tile_budget points, each tile in flight with two rings of leaves around it.
MemoryPlan RefinePlanFor(const EngineOptions& options, uint64_t target_points, int threads);

// Whether comparing two clouds held whole in memory, as `pcm simplify --report` does after the
// job, fits options.memory_limit: RESOURCE_EXHAUSTED naming what it needs and the limit when not.
// The comparison holds both clouds and a k-d tree over each: about 72 bytes a point of either.
Status CheckComparisonFits(const EngineOptions& options, uint64_t original_points,
                           uint64_t test_points);

// A job's own directory under a parent, "pcm-<ProcessTag()>-XXXXXX", removed with everything in
// it when this goes. Move-only.
class JobDirectory {
 public:
  // Creates it: RESOURCE_EXHAUSTED or FAILED_PRECONDITION naming the path when it cannot.
  static Result<JobDirectory> Create(const std::filesystem::path& parent);
  JobDirectory(JobDirectory&& other) noexcept;
  JobDirectory& operator=(JobDirectory&& other) noexcept;
  JobDirectory(const JobDirectory&) = delete;
  JobDirectory& operator=(const JobDirectory&) = delete;
  ~JobDirectory();

  const std::filesystem::path& path() const { return path_; }

 private:
  explicit JobDirectory(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;
};

// Removes the "pcm-<tag>-*" directories under `parent` whose process is gone (a job killed
// before it could clean up; LeftByAGoneProcess). Returns how many; errors are ignored (the next
// sweep retries). Call it before this process makes its own job directories there.
size_t SweepStaleJobDirectories(const std::filesystem::path& parent);

// The parent EngineOptions::work_dir names: itself, or the system's temporary directory.
std::filesystem::path WorkDirParent(const EngineOptions& options);

}  // namespace pcm
