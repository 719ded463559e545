// What refined-vs-original comparison measures in each octree leaf (docs/algorithms.md §5, thesis
// §6.2.2): the class, λ0, a crease's angle and a corner's solid angle.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/features/classify.h"
#include "core/features/plane_fit.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

// Crease angle B of thesis §6.2.2 (Figure 27): the opening angle of the wedge that two fitted
// half-planes form on the side where their points lie, B = π − ∠(n_a, n_b) once each normal is
// signed so that the other plane's inlier mean lies behind it. Radians in [0, π]: π/2 for a
// cube's edge, π for a flat leaf, near 0 for a knife edge. Needs no normal orientation.
double CreaseAngle(const Plane& a, const Plane& b);

// Corner measure, instead of the thesis's rasterised solid angle (§6.2.2, Figure 28: the area of
// the corner projected onto a tangent plane of the unit sphere, counted in grid cells): the exact
// solid angle, in steradians, of the trihedral cone the three fitted planes bound at their common
// point, on the side where the points lie. Each normal n_i is signed so the other two planes'
// inlier means lie behind it; the cone is {x : n_i·(x − apex) ≤ 0 for all i}, and its solid angle
// comes from its edge directions by Van Oosterom and Strackee's formula. π/2 for a cube's corner
// (4π/8), smaller for sharper spikes; the measure is the same whether the corner is convex or
// concave. NaN when the three normals are (nearly) linearly dependent.
double CornerSolidAngle(const Plane& a, const Plane& b, const Plane& c);

// One cloud's points grouped by the leaves of a common octree structure.
struct LeafPointSets {
  std::vector<Vec3f> positions;   // leaf by leaf; within a leaf sorted lexicographically (x, y, z)
  std::vector<uint64_t> offsets;  // leaf i holds positions[offsets[i], offsets[i + 1])
  std::span<const Vec3f> Of(size_t leaf) const {
    return std::span<const Vec3f>(positions).subspan(offsets[leaf],
                                                     offsets[leaf + 1] - offsets[leaf]);
  }
  size_t leaf_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

// Sorts each leaf's points so that every analysis depends on the set of points, not their order
// (a cloud compared with a reordered copy of itself then gives identical measures).
void SortWithinLeaves(LeafPointSets& sets);

struct LeafMeasure {
  uint32_t points = 0;  // this cloud's points in the leaf; 0: the leaf vanished in this cloud
  // Flat, crease or corner (never kSpecial) when points > 0.
  LeafClass leaf_class = LeafClass::kFlat;
  // Fewer than special_below points: classified from its points and its neighbours', as
  // simplification does (ClassifyLeaves' acts_as): a crease or corner found so counts only when
  // its crease line or apex passes within half a cell of one of the leaf's points, else the leaf
  // is flat. The measures below then come from the neighbourhood too.
  bool by_neighbourhood = false;
  double l0 = 0;  // normalised smallest eigenvalue (flatness, §4.3)
  double crease_angle = std::numeric_limits<double>::quiet_NaN();  // crease leaves, radians
  double solid_angle = std::numeric_limits<double>::quiet_NaN();   // corner leaves, steradians
};

// Measures every leaf of `sets` with the project's classification (AnalyzeLeaf, Table 6 plus the
// plane fit), seeded by SeedFor(seed, leaf key) so both clouds draw alike. A crease or corner leaf
// whose class came without planes gets a fit of 2 or 3 planes of its own (same tolerance); the
// angle stays NaN when that fit finds too few. `octree` is the structure `sets` is grouped by
// (its leaves and their adjacency; its own points are not read). Parallel over leaves;
// deterministic.
std::vector<LeafMeasure> MeasureLeaves(const LeafPointSets& sets, const Octree& octree,
                                       const ClassifyOptions& options, uint64_t seed);

}  // namespace pcm
