#include "core/compare/leaf_measures.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "core/base/random.h"
#include "core/compare/parallel.h"
#include "core/geometry/box.h"
#include "core/simplify/leaf_selection.h"

namespace pcm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// `normal` flipped, if need be, so that the points `behind` lie on its negative side on balance.
Vec3d SignedAway(const Plane& plane, std::initializer_list<Vec3d> behind) {
  double side = 0;
  for (const Vec3d& q : behind) side += plane.normal.dot(q - plane.point);
  return side > 0 ? Vec3d(-plane.normal) : plane.normal;
}

// Planes of a crease (2) or corner (3) leaf: the classification's own, else a fit of our own.
PlaneFit PlanesFor(std::span<const Vec3f> points, const LeafFeatures& features, int wanted,
                   const ClassifyOptions& options, uint64_t seed) {
  if (features.fit.plane_count >= wanted) return features.fit;
  const float diagonal = BoundingBox(points).Diagonal();
  if (!(diagonal > 0) || points.size() < 3) return {};
  PlaneFitOptions fit_options;
  fit_options.tolerance = options.plane_tolerance * diagonal;
  fit_options.max_planes = wanted;
  Rng rng(SeedFor(seed, static_cast<uint64_t>(wanted)));
  return FitPlanes(points, fit_options, rng);
}

LeafMeasure Measure(std::span<const Vec3f> points, const LeafFeatures& features,
                    const ClassifyOptions& options, uint64_t seed) {
  LeafMeasure m;
  m.leaf_class =
      features.leaf_class == LeafClass::kSpecial ? LeafClass::kFlat : features.leaf_class;
  m.l0 = features.eigen.l0();
  if (m.leaf_class == LeafClass::kCrease) {
    const PlaneFit fit = PlanesFor(points, features, 2, options, seed);
    if (fit.plane_count >= 2) m.crease_angle = CreaseAngle(fit.planes[0], fit.planes[1]);
  } else if (m.leaf_class == LeafClass::kCorner) {
    const PlaneFit fit = PlanesFor(points, features, 3, options, seed);
    if (fit.plane_count >= 3) {
      m.solid_angle = CornerSolidAngle(fit.planes[0], fit.planes[1], fit.planes[2]);
    }
  }
  return m;
}

bool IsFeature(LeafClass c) { return c == LeafClass::kCrease || c == LeafClass::kCorner; }

}  // namespace

double CreaseAngle(const Plane& a, const Plane& b) {
  const Vec3d na = SignedAway(a, {b.point}), nb = SignedAway(b, {a.point});
  return std::numbers::pi - std::acos(std::clamp(na.dot(nb), -1.0, 1.0));
}

double CornerSolidAngle(const Plane& a, const Plane& b, const Plane& c) {
  const Vec3d n[3] = {SignedAway(a, {b.point, c.point}), SignedAway(b, {a.point, c.point}),
                      SignedAway(c, {a.point, b.point})};
  if (std::abs(n[0].dot(n[1].cross(n[2]))) < 1e-6) return kNaN;
  Vec3d edge[3];  // edge k lies on the two planes other than k, inside plane k's half-space
  for (int k = 0; k < 3; ++k) {
    Vec3d e = n[(k + 1) % 3].cross(n[(k + 2) % 3]).normalized();
    edge[k] = n[k].dot(e) > 0 ? Vec3d(-e) : e;
  }
  const double triple = std::abs(edge[0].dot(edge[1].cross(edge[2])));
  const double denominator = 1 + edge[0].dot(edge[1]) + edge[1].dot(edge[2]) + edge[2].dot(edge[0]);
  return 2 * std::atan2(triple, denominator);
}

void SortWithinLeaves(LeafPointSets& sets) {
  compare_internal::ForEachIndex(sets.leaf_count(), 64, [&](size_t leaf) {
    auto begin = sets.positions.begin() + static_cast<ptrdiff_t>(sets.offsets[leaf]);
    auto end = sets.positions.begin() + static_cast<ptrdiff_t>(sets.offsets[leaf + 1]);
    std::sort(begin, end, [](const Vec3f& p, const Vec3f& q) {
      return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
    });
  });
}

std::vector<LeafMeasure> MeasureLeaves(const LeafPointSets& sets, const Octree& octree,
                                       const ClassifyOptions& options, uint64_t seed) {
  const std::span<const Leaf> leaves = octree.leaves();
  std::vector<LeafMeasure> out(leaves.size());
  ClassifyOptions neighbourhood_options = options;
  neighbourhood_options.special_below = 0;
  compare_internal::ForEachIndex(leaves.size(), 32, [&](size_t i) {
    const std::span<const Vec3f> own = sets.Of(i);
    if (own.empty()) return;  // vanished: points stays 0
    const uint64_t leaf_seed = SeedFor(seed, leaves[i].key.value());
    LeafMeasure m;
    if (own.size() >= options.special_below) {
      m = Measure(own, AnalyzeLeaf(own, options, leaf_seed), options, leaf_seed);
    } else {
      std::vector<uint32_t> adjacent;
      octree.Adjacent(static_cast<uint32_t>(i), adjacent);
      std::vector<Vec3f> gathered(own.begin(), own.end());
      for (uint32_t j : adjacent) {
        const auto theirs = sets.Of(j);
        gathered.insert(gathered.end(), theirs.begin(), theirs.end());
      }
      LeafFeatures features = AnalyzeLeaf(gathered, neighbourhood_options, leaf_seed);
      const double cell_side = octree.root().CellSide(leaves[i].key.level());
      const bool isolated = gathered.size() < options.special_below;  // too few to say more
      if (isolated || (IsFeature(features.leaf_class) &&
                       !FeatureCrossesLeaf(MakeLeafGeometry(features), own, cell_side))) {
        features.leaf_class = LeafClass::kFlat;
        features.fit.plane_count = 0;
      }
      m = Measure(gathered, features, options, leaf_seed);
      m.by_neighbourhood = true;
    }
    m.points = static_cast<uint32_t>(own.size());
    out[i] = m;
  });
  return out;
}

}  // namespace pcm
