#include "core/pipeline/engine.h"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "core/base/byte_size.h"
#include "core/base/process_tag.h"

namespace pcm {
namespace {

constexpr uint64_t kMinimumMemoryLimit = uint64_t{64} << 20;
// What the process holds besides the job: code, libraries, the reader's and writer's buffers.
constexpr uint64_t kFixedBytes = uint64_t{48} << 20;
// Per point of the whole cloud, for as long as a simplify job runs: the flat grid's density, a
// byte a leaf (at about 0.15 leaves a point), and the links and frames between orientation
// blocks (0.35 bytes a point at 50 M points), with margin. The leaves' budgets wait on disk.
constexpr uint64_t kBytesPerCloudPoint = 1;
// The same for refinement: its global index of each round's leaves, 16 bytes a leaf at about
// 0.2 leaves a point.
constexpr uint64_t kRefineBytesPerCloudPoint = 4;
// Per point of a tile in flight: its points in leaf order (12), its halo, the leaves' analysis,
// the octree's scratch, the output; measured at about 45 on the bundled models, with margin.
constexpr uint64_t kBytesPerTilePoint = 64;
// Per point of a cloud simplified whole in memory (measured: 34 at 1 M points, 24 at 10 M).
constexpr uint64_t kBytesPerWholePoint = 40;
// Per output point of a cloud refined whole in memory (measured: 68 at 10 M points).
constexpr uint64_t kRefineBytesPerWholePoint = 72;
// Per point of a refinement tile in flight: its points and two rings of leaves around them
// (25 bytes each), their fans (40) and fitted surfaces (24), the spokes' lengths and the new
// points (up to 3 a point, 25 bytes each), with margin.
constexpr uint64_t kRefineBytesPerTilePoint = 320;
// Per point of either cloud of a comparison in memory (core/compare): the points, the k-d tree
// over each and the distances (measured: 67 at 1 M and at 10 M original points).
constexpr uint64_t kCompareBytesPerPoint = 72;

}  // namespace

Status ValidateEngineOptions(const EngineOptions& options) {
  if (options.memory_limit < kMinimumMemoryLimit) {
    return InvalidArgumentError("memory limit " + FormatByteSize(options.memory_limit) +
                                " is below the least a job needs, " +
                                FormatByteSize(kMinimumMemoryLimit));
  }
  return Status::Ok();
}

Status CheckOutputLimit(const EngineOptions& options, uint64_t points) {
  if (options.max_output_points == 0 || points <= options.max_output_points) return Status::Ok();
  return ResourceExhaustedError(
      "the output of " + std::to_string(points) + " points is beyond the limit of " +
      std::to_string(options.max_output_points) + " points a job (--max-output-points-per-job)");
}

MemoryPlan MemoryPlanFor(const EngineOptions& options, uint64_t points, int threads) {
  MemoryPlan plan;
  const unsigned cores = threads > 0 ? static_cast<unsigned>(threads)
                                     : std::max(1u, std::thread::hardware_concurrency());
  plan.tiles_in_flight = std::max<size_t>(1, cores);
  plan.distribute_buffer_bytes =
      static_cast<size_t>(std::clamp<uint64_t>(options.memory_limit / 16, 4 << 20, 64 << 20));
  const uint64_t held = kFixedBytes + plan.distribute_buffer_bytes + points * kBytesPerCloudPoint;
  const uint64_t for_tiles =
      options.memory_limit > held ? options.memory_limit - held : options.memory_limit / 4;
  // The whole cloud as one tile uses every core within it; else each of `cores` tiles in flight
  // gets its share.
  plan.in_memory_points =
      options.tile_budget > 0 ? options.tile_budget : for_tiles / kBytesPerWholePoint;
  plan.tile_budget = options.tile_budget > 0
                         ? options.tile_budget
                         : for_tiles / (kBytesPerTilePoint * plan.tiles_in_flight);
  plan.tile_budget = std::max<uint64_t>(plan.tile_budget, 4096);
  return plan;
}

MemoryPlan RefinePlanFor(const EngineOptions& options, uint64_t target_points, int threads) {
  MemoryPlan plan = MemoryPlanFor(options, 0, threads);
  const uint64_t held =
      kFixedBytes + plan.distribute_buffer_bytes + target_points * kRefineBytesPerCloudPoint;
  const uint64_t for_tiles =
      options.memory_limit > held ? options.memory_limit - held : options.memory_limit / 4;
  const uint64_t whole = options.memory_limit > kFixedBytes
                             ? (options.memory_limit - kFixedBytes) / kRefineBytesPerWholePoint
                             : 0;
  plan.in_memory_points = options.tile_budget > 0 ? std::min(options.tile_budget, whole) : whole;
  plan.tile_budget = options.tile_budget > 0
                         ? options.tile_budget
                         : for_tiles / (kRefineBytesPerTilePoint * plan.tiles_in_flight);
  plan.tile_budget = std::max<uint64_t>(plan.tile_budget, 4096);
  return plan;
}

Status CheckComparisonFits(const EngineOptions& options, uint64_t original_points,
                           uint64_t test_points) {
  const uint64_t needs = kFixedBytes + (original_points + test_points) * kCompareBytesPerPoint;
  if (needs <= options.memory_limit) return Status::Ok();
  return ResourceExhaustedError("comparing " + std::to_string(original_points) + " with " +
                                std::to_string(test_points) + " points in memory needs about " +
                                FormatByteSize(needs) + ", above the memory limit of " +
                                FormatByteSize(options.memory_limit));
}

std::filesystem::path WorkDirParent(const EngineOptions& options) {
  if (!options.work_dir.empty()) return options.work_dir;
  std::error_code ignored;
  std::filesystem::path temp = std::filesystem::temp_directory_path(ignored);
  return temp.empty() ? std::filesystem::path("/tmp") : temp;
}

Result<JobDirectory> JobDirectory::Create(const std::filesystem::path& parent) {
  std::string pattern = (parent / ("pcm-" + ProcessTag() + "-XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    const int error = errno;
    const StatusCode code = error == ENOSPC || error == EDQUOT ? StatusCode::kResourceExhausted
                                                               : StatusCode::kFailedPrecondition;
    return Status(code, "work dir: cannot create a job directory in " + parent.string() + ": " +
                            std::strerror(error));
  }
  return JobDirectory(std::filesystem::path(pattern));
}

JobDirectory::JobDirectory(JobDirectory&& other) noexcept : path_(std::exchange(other.path_, {})) {}

JobDirectory& JobDirectory::operator=(JobDirectory&& other) noexcept {
  if (this != &other) {
    JobDirectory gone(std::move(*this));
    path_ = std::exchange(other.path_, {});
  }
  return *this;
}

JobDirectory::~JobDirectory() {
  if (path_.empty()) return;
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

size_t SweepStaleJobDirectories(const std::filesystem::path& parent) {
  size_t swept = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(parent, error)) {
    const std::string name = entry.path().filename().string();
    // "pcm-<tag>-XXXXXX"
    constexpr size_t kPrefix = 4, kSuffix = 7;
    if (name.rfind("pcm-", 0) != 0 || name.size() <= kPrefix + kSuffix) continue;
    if (name[name.size() - kSuffix] != '-') continue;
    const std::string_view tag =
        std::string_view(name).substr(kPrefix, name.size() - kPrefix - kSuffix);
    if (!LeftByAGoneProcess(tag)) continue;
    std::error_code ignored;
    if (std::filesystem::remove_all(entry.path(), ignored) > 0) ++swept;
  }
  return swept;
}

}  // namespace pcm
