#include "core/features/pca.h"

#include <cassert>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace pcm {
namespace {

EigenSystem FromCovariance(const Vec3d& mean, const Eigen::Matrix3d& covariance, uint32_t count) {
  EigenSystem out;
  out.mean = mean;
  out.count = count;
  // Scale to unit trace first: computeDirect is accurate for well-scaled 3×3 matrices.
  const double trace = covariance.trace();
  if (!(trace > 0)) return out;  // coincident points: no spread, identity frame
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance / trace);
  Vec3d values = solver.eigenvalues().cwiseMax(0.0);
  const double sum = values.sum();
  out.values = sum > 0 ? Vec3d(values / sum) : Vec3d::Zero();
  out.vectors = solver.eigenvectors();
  // Right-handed: e2 = e0 × e1, so that frames are reproducible.
  out.vectors.col(2) = out.vectors.col(0).cross(out.vectors.col(1)).normalized();
  out.spread = trace;
  return out;
}

}  // namespace

EigenSystem AnalyzePoints(std::span<const Vec3f> points) {
  assert(!points.empty());
  Vec3d mean = Vec3d::Zero();
  for (const Vec3f& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Vec3f& p : points) {
    const Vec3d d = p.cast<double>() - mean;
    covariance.noalias() += d * d.transpose();
  }
  covariance /= static_cast<double>(points.size());
  return FromCovariance(mean, covariance, static_cast<uint32_t>(points.size()));
}

void MomentAccumulator::Add(std::span<const Vec3f> points) {
  for (const Vec3f& p : points) {
    const Vec3d d = p.cast<double>() - origin_;
    sum_ += d;
    sum_outer_.noalias() += d * d.transpose();
  }
  count_ += static_cast<uint32_t>(points.size());
}

EigenSystem MomentAccumulator::Solve() const {
  assert(count_ > 0);
  const double n = count_;
  const Vec3d mean_offset = sum_ / n;
  const Eigen::Matrix3d covariance = sum_outer_ / n - mean_offset * mean_offset.transpose();
  return FromCovariance(origin_ + mean_offset, covariance, count_);
}

}  // namespace pcm
