#include "core/refine/local_surface.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace pcm {

LocalSurface LocalSurface::FromCoefficients(const Vec3d& origin, const Vec3d& normal,
                                            const float coefficients[6]) {
  LocalSurface s = Fit(origin, normal, {});
  for (int k = 0; k < 6; ++k) s.coefficients_[k] = coefficients[k];
  return s;
}

LocalSurface LocalSurface::Fit(const Vec3d& origin, const Vec3d& normal,
                               std::span<const Vec3d> points) {
  LocalSurface s;
  s.origin_ = origin;
  s.normal_ = normal;
  const Vec3d helper = std::abs(normal.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  s.t1_ = normal.cross(helper).normalized();
  s.t2_ = normal.cross(s.t1_);
  if (points.size() < 3) return s;

  double mean_d2 = 0;
  for (const Vec3d& p : points) mean_d2 += (p - origin).squaredNorm();
  mean_d2 /= static_cast<double>(points.size());
  if (!(mean_d2 > 0)) return s;
  const int terms = points.size() >= 6 ? 6 : 3;  // quadric, or plane: d x + e y + f
  Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  // Coordinates scaled by the typical distance so the system is well conditioned.
  const double scale = 1.0 / std::sqrt(mean_d2);
  for (const Vec3d& p : points) {
    const Vec3d d = (p - origin) * scale;
    const double x = d.dot(s.t1_), y = d.dot(s.t2_), z = d.dot(normal);
    const double r2 = d.squaredNorm();
    const double w = 1.0 / ((1.0 + r2) * (1.0 + r2));  // falls off like a Gaussian, cheaper
    Eigen::Matrix<double, 6, 1> row;
    if (terms == 6) {
      row << x * x, x * y, y * y, x, y, 1;
    } else {
      row << x, y, 1, 0, 0, 0;
    }
    normal_matrix += w * row * row.transpose();
    rhs += w * z * row;
  }
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
  if (terms == 6) {
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(
        normal_matrix +
        1e-9 * std::max(normal_matrix.trace(), 1e-300) * Eigen::Matrix<double, 6, 6>::Identity());
    if (solver.info() != Eigen::Success || !solver.isPositive()) return s;
    x = solver.solve(rhs);
  } else {
    const Eigen::Matrix3d block = normal_matrix.topLeftCorner<3, 3>();
    const Eigen::LDLT<Eigen::Matrix3d> solver(block + 1e-9 * std::max(block.trace(), 1e-300) *
                                                          Eigen::Matrix3d::Identity());
    if (solver.info() != Eigen::Success || !solver.isPositive()) return s;
    x.head<3>() = solver.solve(rhs.head<3>());
  }
  if (!x.allFinite()) return s;
  // Back to unscaled units: h = z / scale, coordinates x / scale.
  if (terms == 6) {
    for (int k = 0; k < 3; ++k) s.coefficients_[k] = x[k] * scale;
    for (int k = 3; k < 5; ++k) s.coefficients_[k] = x[k];
    s.coefficients_[5] = x[5] / scale;
  } else {
    s.coefficients_[3] = x[0];
    s.coefficients_[4] = x[1];
    s.coefficients_[5] = x[2] / scale;
  }
  return s;
}

Vec3d LocalSurface::Project(const Vec3d& q) const {
  const Vec3d d = q - origin_;
  const double x = d.dot(t1_), y = d.dot(t2_);
  const double* c = coefficients_;
  const double h = c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y + c[5];
  return origin_ + x * t1_ + y * t2_ + h * normal_;
}

Vec3d LocalSurface::NormalAt(const Vec3d& q) const {
  const Vec3d d = q - origin_;
  const double x = d.dot(t1_), y = d.dot(t2_);
  const double* c = coefficients_;
  const double hx = 2 * c[0] * x + c[1] * y + c[3];
  const double hy = c[1] * x + 2 * c[2] * y + c[4];
  return (normal_ - hx * t1_ - hy * t2_).normalized();
}

}  // namespace pcm
