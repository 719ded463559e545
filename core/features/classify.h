// Leaf classification (docs/algorithms.md §2, thesis Table 6), refined by a robust plane fit.
#pragma once

#include <cstdint>
#include <span>

#include "core/base/status.h"
#include "core/features/pca.h"
#include "core/features/plane_fit.h"

namespace pcm {

enum class LeafClass : uint8_t { kFlat = 0, kCrease = 1, kCorner = 2, kSpecial = 3 };
inline constexpr int kLeafClassCount = 4;
const char* LeafClassName(LeafClass leaf_class);

// Which rule decided a leaf's class, so tests and reports can count them.
enum class ClassRule : uint8_t {
  kCornerThreshold = 0,  // λ0 ≥ corner_min_l0
  kCreaseThreshold = 1,  // λ2 ≥ crease_min_l2 and λ0/λ1 ≥ crease_min_ratio
  kFlatThreshold = 2,    // λ0 ≤ flat_max_l0
  kNearest = 3,          // no rule matched: the class nearest to the thresholds
  kPlaneFit = 4,         // the plane fit overruled the eigenvalues
  kSpecial = 5,          // too few points for PCA
};
inline constexpr int kClassRuleCount = 6;
const char* ClassRuleName(ClassRule rule);

struct ClassifyOptions {
  // Table 6: flat if λ0 ≤ 0.09.
  double flat_max_l0 = 0.09;
  // Table 6: crease if λ2 ≥ 0.40 and λ0/λ1 ≥ 0.25.
  double crease_min_l2 = 0.40;
  double crease_min_ratio = 0.25;
  // Table 6: corner if λ0 ≥ 0.27.
  double corner_min_l0 = 0.27;
  // §4.4.1: leaves with fewer points are special (PCA unreliable).
  uint32_t special_below = 13;
  // Flat leaves with λ0 above this (and all crease and corner leaves) are checked with a plane
  // fit: one plane holding ≥ 90 % of the points makes the leaf flat, two a crease, three a
  // corner. Table 6 alone calls a cube's corner a crease (λ = 1/6, 5/12, 5/12); the fit does not.
  double plane_fit_min_l0 = 0.03;
  bool use_plane_fit = true;
  // Inlier distance of the plane fit, as a share of the leaf's bounding-box diagonal.
  double plane_tolerance = 0.04;
};

// INVALID_ARGUMENT naming the threshold or tolerance and what is allowed.
Status ValidateClassifyOptions(const ClassifyOptions& options);

struct LeafFeatures {
  EigenSystem eigen;
  LeafClass leaf_class = LeafClass::kSpecial;
  ClassRule rule = ClassRule::kSpecial;
  // The planes found when the fit ran (crease: 2, corner: 3), largest first; else none.
  PlaneFit fit;
};

// Classifies by Table 6 alone: corner, then crease, then flat, else the nearest class.
// Does not produce kSpecial.
LeafFeatures ClassifyEigenSystem(const EigenSystem& eigen, const ClassifyOptions& options);

// The whole analysis of one leaf: PCA, Table 6, and the plane fit where it applies. `seed` feeds
// the plane fit's random draws (derive it from the job seed and the leaf's key).
// REQUIRES: !points.empty().
LeafFeatures AnalyzeLeaf(std::span<const Vec3f> points, const ClassifyOptions& options,
                         uint64_t seed);

}  // namespace pcm
