// The surface near a point, fitted to its neighbours: how refinement brings Loop's approximating
// new points back onto the scanned surface instead of letting the model shrink (docs/algorithms.md
// §4).
#pragma once

#include <span>

#include "core/geometry/point_batch.h"

namespace pcm {

// A height field over a point's tangent plane, h(x, y) = a x² + b xy + c y² + d x + e y + f in
// the frame (origin; t1, t2, normal), fitted by weighted least squares (weights 1 / (1 + r²)²,
// r the distance to the origin in units of the points' RMS distance).
class LocalSurface {
 public:
  LocalSurface() = default;
  // Fits to `points` around `origin` with unit `normal`. With fewer than 6 points, or points that
  // do not span the plane, it fits a plane; with fewer than 3 it is the tangent plane.
  static LocalSurface Fit(const Vec3d& origin, const Vec3d& normal, std::span<const Vec3d> points);

  // The surface point straight above or below q (along the frame's normal) and the unit surface
  // normal there, on the side of the frame's normal.
  Vec3d Project(const Vec3d& q) const;
  Vec3d NormalAt(const Vec3d& q) const;

  // Coefficients a, b, c, d, e, f.
  const double* coefficients() const { return coefficients_; }
  // The surface Fit(origin, normal, ...) gave these coefficients: the frame follows from the
  // normal alone, so a surface is stored as its coefficients.
  static LocalSurface FromCoefficients(const Vec3d& origin, const Vec3d& normal,
                                       const float coefficients[6]);

 private:
  Vec3d origin_ = Vec3d::Zero();
  Vec3d t1_ = Vec3d::UnitX(), t2_ = Vec3d::UnitY(), normal_ = Vec3d::UnitZ();
  double coefficients_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace pcm
