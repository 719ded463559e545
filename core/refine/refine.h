// Refinement (docs/algorithms.md §4, thesis ch. 5): a compact cloud becomes dense again by Loop's
// subdivision rules applied on virtual triangle fans, round after round on a shifted octree, with
// every new point brought back onto the locally fitted surface so the model does not shrink.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/refine/fan.h"

namespace pcm {

struct RefineOptions {
  // The output size: exactly one of these. factor: output = factor × input points (> 1 adds
  // points; 1 copies). target_points: the output count. rate: output = rate × original_points,
  // the dense cloud's size the compact file records (pcm simplify writes it).
  std::optional<double> factor;
  std::optional<uint64_t> target_points;
  std::optional<double> rate;
  std::optional<uint64_t> original_points;
  // Octree leaves gather each fan's candidates; docs/algorithms.md §4 wants leaves of 4–12 points.
  int leaf_capacity = 12;
  int max_rounds = 8;
  FanOptions fan{};
};

// INVALID_ARGUMENT naming the option, the value and what is allowed (target_points at most
// kMaxCloudPoints, core/base/point_limits.h).
Status ValidateRefineOptions(const RefineOptions& options);

// The output size the options ask for, for a cloud of `input_points`: INVALID_ARGUMENT naming the
// option when it is below the input (refinement only adds points) or above kMaxCloudPoints (a
// factor or rate product is compared before it is converted, so any double is safe), or when
// `rate` is given and the original count is not known.
Result<uint64_t> RefineTarget(const RefineOptions& options, uint64_t input_points);

struct RefineRound {
  uint64_t points_before = 0;
  uint64_t candidates = 0;  // fan spokes that could take a new point
  uint64_t added = 0;
};

struct RefineStats {
  uint64_t input_points = 0;
  uint64_t target_points = 0;
  uint64_t output_points = 0;
  bool target_reached = true;
  std::string shortfall;  // why, when not reached
  std::vector<RefineRound> rounds;
  std::array<uint64_t, kFeatureCount> added_by_feature{};
  // Bounding-box extents before and after, and the largest relative change of one (negative: the
  // model shrank), so users see what Loop's approximating rules would otherwise do.
  Vec3d input_extent = Vec3d::Zero();
  Vec3d output_extent = Vec3d::Zero();
  double extent_change = 0;
  // The mean distance new points moved onto the fitted surface, relative to the box diagonal.
  double mean_projection = 0;
  double seconds = 0;
};

struct RefineResult {
  // The input's points and the new ones, with unit normals and feature tags. Deterministic order.
  PointBatch points;
  RefineStats stats;
};

// Refines `cloud`, which must carry unit normals oriented consistently (as pcm simplify writes;
// FAILED_PRECONDITION otherwise) and may carry feature tags (missing tags count as flat). The
// input's points are kept unchanged: they are samples of the surface, and Loop's vertex rule would
// only move them off it. Deterministic for any number of threads. CANCELLED when asked.
Result<RefineResult> Refine(PointBatch cloud, const RefineOptions& options,
                            const JobContext& context = {});

}  // namespace pcm
