// Gross outliers: the few points so far from the rest of a cloud that one octree cannot hold both
// (a bird, a multipath echo, a coordinate gone wrong). One point 10^6 diagonals away makes the
// root cube a million times larger than the cloud, and the 21 levels of NodeKey then end in cells
// that each hold a large piece of it: the result is wrecked.
//
// The rule (docs/algorithms.md, "Gross outliers"): per axis, the bulk runs from the
// ceil(n / 1000)-th smallest coordinate to the ceil(n / 1000)-th largest; its extent E is the
// largest of the three. The fence is the bulk's box grown by kFenceReach * E on every side, and
// points outside it are set aside. A cloud of fewer than kMinFencedPoints has no fence: its bulk
// says little, and so small a cloud costs nothing however far its points are. The rank statistics
// come from a histogram of the coordinates' leading 16 bits (sign, exponent and 7 mantissa bits),
// so they cost one pass, 1.5 MiB and no sort, do not depend on the points' order, and are rounded
// outward (a bin's bounds), which can only widen the fence. A point kept beyond the bulk costs at
// most log2(1 + 2 * kFenceReach) (about 5) of the octree's levels, which leaves every cloud pcm can
// hold enough depth.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm {

// How far beyond the bulk's box the fence stands, in bulk extents.
inline constexpr double kFenceReach = 16;
inline constexpr uint64_t kMinFencedPoints = 1000;

// An axis-aligned box in double; points inside it or on its faces are kept.
struct Fence {
  Vec3d min = Vec3d::Zero();
  Vec3d max = Vec3d::Zero();

  bool Contains(const Vec3f& p) const {
    const Vec3d q = p.cast<double>();
    return (q.array() >= min.array()).all() && (q.array() <= max.array()).all();
  }
};

// Counts of the coordinates of a cloud's points by their leading 16 bits, per axis.
// Not thread-safe.
class CoordinateHistogram {
 public:
  CoordinateHistogram();

  // REQUIRES: finite positions.
  void Add(std::span<const Vec3f> positions);

  // The fence of the points added so far; nullopt for fewer than kMinFencedPoints.
  std::optional<Fence> FenceOfBulk() const;

 private:
  static constexpr size_t kBins = size_t{1} << 16;
  // The bin holding the rank-th smallest (0-based) coordinate on `axis`. REQUIRES: rank < points.
  uint32_t BinOfRank(int axis, uint64_t rank) const;

  std::array<std::vector<uint64_t>, 3> counts_;
  uint64_t points_ = 0;
};

// Removes from `points` those outside `fence`, keeping the others in order; returns how many went.
uint64_t RemoveOutside(const Fence& fence, PointBatch& points);

}  // namespace pcm
