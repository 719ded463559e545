#include "core/features/classify.h"

#include <string>

#include <algorithm>
#include <cmath>

#include "core/geometry/box.h"

namespace pcm {

Status ValidateClassifyOptions(const ClassifyOptions& c) {
  for (double v : {c.flat_max_l0, c.crease_min_l2, c.corner_min_l0, c.crease_min_ratio}) {
    if (!(v >= 0 && v <= 1)) {
      return InvalidArgumentError("classification threshold " + std::to_string(v) +
                                  " is outside [0, 1]");
    }
  }
  if (!(c.plane_tolerance > 0 && c.plane_tolerance < 1)) {
    return InvalidArgumentError("plane tolerance " + std::to_string(c.plane_tolerance) +
                                " is outside (0, 1)");
  }
  return Status::Ok();
}

const char* LeafClassName(LeafClass leaf_class) {
  switch (leaf_class) {
    case LeafClass::kFlat:
      return "flat";
    case LeafClass::kCrease:
      return "crease";
    case LeafClass::kCorner:
      return "corner";
    case LeafClass::kSpecial:
      return "special";
  }
  return "unknown";
}

const char* ClassRuleName(ClassRule rule) {
  switch (rule) {
    case ClassRule::kCornerThreshold:
      return "corner threshold";
    case ClassRule::kCreaseThreshold:
      return "crease threshold";
    case ClassRule::kFlatThreshold:
      return "flat threshold";
    case ClassRule::kNearest:
      return "nearest class";
    case ClassRule::kPlaneFit:
      return "plane fit";
    case ClassRule::kSpecial:
      return "special";
  }
  return "unknown";
}

LeafFeatures ClassifyEigenSystem(const EigenSystem& eigen, const ClassifyOptions& options) {
  LeafFeatures out;
  out.eigen = eigen;
  const double l0 = eigen.l0(), l1 = eigen.l1(), l2 = eigen.l2();
  const double ratio = l1 > 0 ? l0 / l1 : 0;
  auto set = [&](LeafClass c, ClassRule r) {
    out.leaf_class = c;
    out.rule = r;
  };
  if (l0 >= options.corner_min_l0) {
    set(LeafClass::kCorner, ClassRule::kCornerThreshold);
  } else if (l2 >= options.crease_min_l2 && ratio >= options.crease_min_ratio) {
    set(LeafClass::kCrease, ClassRule::kCreaseThreshold);
  } else if (l0 <= options.flat_max_l0) {
    set(LeafClass::kFlat, ClassRule::kFlatThreshold);
  } else {
    // Distances to each rule's region, in eigenvalue units.
    const double to_flat = l0 - options.flat_max_l0;
    const double to_corner = options.corner_min_l0 - l0;
    const double to_crease = std::max(0.0, options.crease_min_l2 - l2) +
                             std::max(0.0, options.crease_min_ratio * l1 - l0);
    if (to_flat <= to_crease && to_flat <= to_corner) {
      set(LeafClass::kFlat, ClassRule::kNearest);
    } else if (to_crease <= to_corner) {
      set(LeafClass::kCrease, ClassRule::kNearest);
    } else {
      set(LeafClass::kCorner, ClassRule::kNearest);
    }
  }
  return out;
}

namespace {

// The class the plane fit supports, or kSpecial when it is inconclusive.
LeafClass ClassFromFit(const PlaneFit& fit) {
  constexpr double kExplained = 0.9;
  double explained = 0;
  for (int k = 0; k < fit.plane_count; ++k) {
    explained += fit.Share(k);
    if (explained >= kExplained) {
      return k == 0 ? LeafClass::kFlat : k == 1 ? LeafClass::kCrease : LeafClass::kCorner;
    }
  }
  return LeafClass::kSpecial;
}

}  // namespace

LeafFeatures AnalyzeLeaf(std::span<const Vec3f> points, const ClassifyOptions& options,
                         uint64_t seed) {
  const EigenSystem eigen = AnalyzePoints(points);
  if (eigen.count < options.special_below) {
    LeafFeatures out;
    out.eigen = eigen;
    return out;
  }
  LeafFeatures out = ClassifyEigenSystem(eigen, options);
  const bool check = out.leaf_class != LeafClass::kFlat || eigen.l0() > options.plane_fit_min_l0;
  if (!options.use_plane_fit || !check) return out;
  const float diagonal = BoundingBox(points).Diagonal();
  if (!(diagonal > 0)) return out;
  Rng rng(seed);
  PlaneFitOptions fit_options;
  fit_options.tolerance = options.plane_tolerance * diagonal;
  out.fit = FitPlanes(points, fit_options, rng);
  const LeafClass fitted = ClassFromFit(out.fit);
  if (fitted != LeafClass::kSpecial && fitted != out.leaf_class) {
    out.leaf_class = fitted;
    out.rule = ClassRule::kPlaneFit;
  }
  // Keep the planes only where the class uses them: two for a crease, three for a corner.
  if (fitted != out.leaf_class || out.leaf_class == LeafClass::kFlat) {
    out.fit.plane_count = 0;
  } else if (out.leaf_class == LeafClass::kCrease) {
    out.fit.plane_count = 2;
  }
  return out;
}

}  // namespace pcm
