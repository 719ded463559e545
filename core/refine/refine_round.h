// One refinement round's steps (docs/algorithms.md §4) on a view of the round's cloud: the whole
// cloud (core/refine/refine.cc) or a tile with the leaves around it (core/refine/tiled_refine.cc).
// Both give each point the same fan and each spoke the same new point, so a tiled round's output is
// the whole round's. Private to core/refine.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/box.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/refine/fan.h"

namespace pcm::refine_internal {

inline constexpr double kShiftOfLeaf = 0.4;   // §4: shift the cube by leaf / 3 .. leaf / 2
inline constexpr double kRoundMargin = 1e-3;  // the cube's margin around a round's box

// The points of a round around the leaves it refines: positions, unit normals and features in the
// leaf order of `tree` (whose leaves index into them), and the leaves [own_begin, own_end) whose
// points make spokes. A whole cloud is its own view; a tile's view holds two rings of leaves
// around its own (a spoke looks at the fan of its far end, which looks at that end's neighbours).
struct RoundView {
  std::span<const Vec3f> positions;
  std::span<const Vec3f> normals;
  std::span<const Feature> features;
  const Octree& tree;
  uint32_t own_begin = 0;
  uint32_t own_end = 0;
  // The leaves whose points need fans, ascending: the own leaves and those adjacent to them.
  // Empty: found from the tree.
  std::span<const uint32_t> fan_leaves = {};

  // The own leaves' points: [FirstOwnPoint(), EndOwnPoint()).
  uint32_t FirstOwnPoint() const;
  uint32_t EndOwnPoint() const;
};

// How far from 1 a normal's length may be and still be taken (and renormalised): other codecs'
// 8-bit normals are about 1 % off.
inline constexpr float kUnitNormalTolerance = 0.05f;

// Makes `cloud` what a round reads: FAILED_PRECONDITION without normals; normals renormalised,
// INVALID_ARGUMENT naming the point when one's length is more than kUnitNormalTolerance off 1;
// missing feature tags become flat.
Status PrepareCloud(PointBatch& cloud);

// A point's local surface (LocalSurface::FromCoefficients), fitted once in the fan pass.
struct StoredSurface {
  std::array<float, 6> coefficients{};
};

// The fans and fitted surfaces of the own leaves' points and of the points of the leaves adjacent
// to them, and the own points' spokes, numbered in point order.
struct RoundFans {
  std::vector<Fan> fans;  // by point of the view; empty where not needed
  std::vector<StoredSurface> surfaces;
  // Own point c's spokes are [first_spoke[c - first], first_spoke[c - first + 1]).
  std::vector<uint64_t> first_spoke;
  uint64_t spokes() const { return first_spoke.back(); }
};

// In parallel; the result does not depend on the number of threads. CANCELLED as soon as each
// thread has finished the chunk of leaves it was on when the context asks (a round of millions
// of points takes seconds: a job must stop well before).
Result<RoundFans> BuildRoundFans(const RoundView& view, const FanOptions& options,
                                 const JobContext& context = {});

// Every own spoke's length, in spoke order.
std::vector<float> SpokeLengths(const RoundView& view, const RoundFans& fans);

// Which spokes a round keeps when it has more than it needs: those longer than `threshold` (they
// span the widest gaps) and the first `ties` of those equal to it, in spoke order.
struct SpokeCut {
  float threshold = 0;
  uint64_t ties = 0;
};
// The cut keeping the `needed` longest of `lengths`. REQUIRES: 1 <= needed < lengths.size().
SpokeCut LongestSpokesCut(std::span<const float> lengths, uint64_t needed);
// Per spoke, 1 when the cut keeps it.
std::vector<uint8_t> KeptSpokes(std::span<const float> lengths, const SpokeCut& cut);

// Writes the new point of every own spoke (of each spoke e with keep[e] when `keep` is not
// empty), in spoke order, into the output spans, which hold exactly that many points, and when
// `moved_each` is not empty how far projection moved each. Returns the sum of those distances.
// In parallel, independent of the threads. CANCELLED as BuildRoundFans, the spans then
// partly written.
Result<double> MakeRoundPoints(const RoundView& view, const RoundFans& fans,
                               std::span<const uint8_t> keep, std::span<Vec3f> positions,
                               std::span<Vec3f> normals, std::span<Feature> features,
                               const JobContext& context = {}, std::span<float> moved_each = {});

// The cube of a round: around the round's box and, after the first round, shifted down by 0.4 of
// the previous round's typical leaf side and grown as much, so no point falls outside.
Cube RoundCube(const Box3f& box, double previous_leaf_side);

// Leaves per level of a round's tree; the median leaf's side is the typical leaf size the next
// round's shift follows.
using LeafLevels = std::array<uint64_t, kMaxOctreeDepth + 1>;
void CountLeafLevels(std::span<const Leaf> leaves, LeafLevels& levels);
double MedianLeafSide(const Cube& root, const LeafLevels& levels);

}  // namespace pcm::refine_internal
