#include "core/refine/refine.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "core/base/point_limits.h"
#include "core/geometry/box.h"
#include "core/octree/octree.h"
#include "core/refine/refine_round.h"
#include "core/refine/tiled_refine.h"

namespace pcm {
namespace {

using Clock = std::chrono::steady_clock;

using refine_internal::RoundView;

Vec3d Extent(std::span<const Vec3f> positions) {
  const Box3f box = BoundingBox(positions);
  return (box.max - box.min).cast<double>();
}

// One round on the whole cloud: fans on this round's octree, then a new point on each spoke (or
// the `needed` longest spokes when the round has more). Appends them to `cloud`.
Status RefineRoundOnce(PointBatch& cloud, double& leaf_side, uint64_t needed,
                       const RefineOptions& options, RefineStats& stats, double& moved_sum,
                       const JobContext& context) {
  const Octree octree =
      Octree::Build(cloud, refine_internal::RoundCube(BoundingBox(cloud.positions()), leaf_side),
                    OctreeOptions{.leaf_capacity = options.leaf_capacity});
  refine_internal::LeafLevels levels{};
  refine_internal::CountLeafLevels(octree.leaves(), levels);
  leaf_side = refine_internal::MedianLeafSide(octree.root(), levels);
  if (context.IsCancelled()) return CancelledError("refine cancelled while building the octree");
  const RoundView view{cloud.positions(),
                       cloud.normals(),
                       cloud.features(),
                       octree,
                       0,
                       static_cast<uint32_t>(octree.leaves().size())};
  PCM_ASSIGN_OR_RETURN(const refine_internal::RoundFans fans,
                       refine_internal::BuildRoundFans(view, options.fan, context));

  const uint64_t spokes = fans.spokes();
  std::vector<uint8_t> keep;
  if (spokes > needed) {
    const std::vector<float> lengths = refine_internal::SpokeLengths(view, fans);
    keep = refine_internal::KeptSpokes(lengths, refine_internal::LongestSpokesCut(lengths, needed));
  }
  const uint64_t added = spokes > needed ? needed : spokes;
  // The cloud's capacity was reserved for the target, so growing it leaves `view` valid.
  const size_t before = cloud.size();
  cloud.Resize(before + added);
  assert(cloud.positions().data() == view.positions.data());
  const auto features = cloud.features().subspan(before);
  PCM_ASSIGN_OR_RETURN(const double moved, refine_internal::MakeRoundPoints(
                                               view, fans, keep, cloud.positions().subspan(before),
                                               cloud.normals().subspan(before), features, context));
  moved_sum += moved;
  stats.rounds.push_back({before, spokes, added});
  for (const Feature f : features) ++stats.added_by_feature[static_cast<int>(f)];
  return Status::Ok();
}

}  // namespace

void CompleteRefineStats(RefineStats& stats, const Vec3d& output_extent, double moved_sum) {
  stats.output_points = stats.input_points;
  for (const RefineRound& round : stats.rounds) stats.output_points += round.added;
  stats.target_reached = stats.output_points >= stats.target_points;
  if (!stats.target_reached) {
    stats.shortfall = "reached " + std::to_string(stats.output_points) + " of " +
                      std::to_string(stats.target_points) + " points in " +
                      std::to_string(stats.rounds.size()) +
                      " rounds: the fans found no more spokes to split";
  }
  stats.output_extent = output_extent;
  stats.extent_change = 0;
  for (int k = 0; k < 3; ++k) {
    if (stats.input_extent[k] <= 0) continue;
    const double change = stats.output_extent[k] / stats.input_extent[k] - 1;
    if (std::abs(change) > std::abs(stats.extent_change)) stats.extent_change = change;
  }
  const uint64_t added = stats.output_points - stats.input_points;
  const double diagonal = stats.input_extent.norm();
  stats.mean_projection = added > 0 && diagonal > 0 ? moved_sum / double(added) / diagonal : 0;
}

namespace {

// `v` as people write it: "0", "2.5", "1e+300".
std::string Shortest(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

// A count asked for as a product, `what` (e.g. "factor 4 × 1000 input points"): refused unless
// it is at most kMaxCloudPoints. Compared as a double before it becomes an integer, since a
// product such as 1e300 has no integer value.
Result<uint64_t> CheckedCount(double wanted, const std::string& what) {
  if (!(wanted <= static_cast<double>(kMaxCloudPoints))) {
    return InvalidArgumentError(what + " asks for " + Shortest(wanted) +
                                " points, above the most a cloud may hold (" +
                                std::to_string(kMaxCloudPoints) + ")");
  }
  return static_cast<uint64_t>(std::llround(wanted));
}

}  // namespace

Status ValidateRefineOptions(const RefineOptions& options) {
  const int given =
      options.factor.has_value() + options.target_points.has_value() + options.rate.has_value();
  if (given != 1) {
    return InvalidArgumentError("give exactly one of factor, target points and rate");
  }
  if (options.factor && !(*options.factor >= 1 && std::isfinite(*options.factor))) {
    return InvalidArgumentError("factor " + Shortest(*options.factor) +
                                " must be at least 1: refinement only adds points");
  }
  if (options.rate && !(*options.rate > 0 && std::isfinite(*options.rate))) {
    return InvalidArgumentError("rate " + Shortest(*options.rate) +
                                " must be positive: it is output points / original points");
  }
  if (options.target_points && *options.target_points > kMaxCloudPoints) {
    return InvalidArgumentError("target points " + std::to_string(*options.target_points) +
                                " is above the most a cloud may hold (" +
                                std::to_string(kMaxCloudPoints) + ")");
  }
  if (options.leaf_capacity < 4) {
    return InvalidArgumentError("leaf capacity " + std::to_string(options.leaf_capacity) +
                                " must be at least 4");
  }
  if (options.max_rounds < 1) return InvalidArgumentError("max rounds must be at least 1");
  return Status::Ok();
}

Result<uint64_t> RefineTarget(const RefineOptions& options, uint64_t input_points) {
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(options));
  uint64_t target = 0;
  if (options.factor) {
    PCM_ASSIGN_OR_RETURN(target, CheckedCount(*options.factor * double(input_points),
                                              "factor " + Shortest(*options.factor) + " × " +
                                                  std::to_string(input_points) + " input points"));
  } else if (options.target_points) {
    target = *options.target_points;
  } else {
    if (!options.original_points) {
      return InvalidArgumentError(
          "rate needs the original point count, which this file does not record (a `pcm "
          "original_points N` header comment, written by pcm simplify): give --factor or "
          "--target-points instead");
    }
    PCM_ASSIGN_OR_RETURN(
        target, CheckedCount(*options.rate * double(*options.original_points),
                             "rate " + Shortest(*options.rate) + " × " +
                                 std::to_string(*options.original_points) + " original points"));
  }
  if (target < input_points) {
    return InvalidArgumentError("the target of " + std::to_string(target) +
                                " points is below the input's " + std::to_string(input_points) +
                                ": refinement only adds points");
  }
  return target;
}

Result<RefineResult> Refine(PointBatch cloud, const RefineOptions& options,
                            const JobContext& context) {
  const auto start = Clock::now();
  if (cloud.empty()) return InvalidArgumentError("the cloud has no points");
  PCM_RETURN_IF_ERROR(refine_internal::PrepareCloud(cloud));
  PCM_ASSIGN_OR_RETURN(const uint64_t target, RefineTarget(options, cloud.size()));
  if (target >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
  }

  cloud.Reserve(target);  // rounds grow the cloud in place (RefineRoundOnce)
  RefineResult result;
  RefineStats& stats = result.stats;
  stats.input_points = cloud.size();
  stats.target_points = target;
  stats.input_extent = Extent(cloud.positions());
  double leaf_side = 0, moved_sum = 0;
  for (int round = 0; round < options.max_rounds && cloud.size() < target; ++round) {
    context.Report(Phase::kRefine, cloud.size(), target);
    PCM_RETURN_IF_ERROR(RefineRoundOnce(cloud, leaf_side, target - cloud.size(), options, stats,
                                        moved_sum, context));
    if (stats.rounds.back().added == 0) break;
  }
  context.Report(Phase::kRefine, cloud.size(), target);
  CompleteRefineStats(stats, Extent(cloud.positions()), moved_sum);
  result.points = std::move(cloud);
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace pcm
