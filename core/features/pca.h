// Principal component analysis of a point set (docs/algorithms.md §2).
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "core/geometry/point_batch.h"

namespace pcm {

struct EigenSystem {
  Vec3d mean = Vec3d::Zero();
  // Normalised eigenvalues λ0 ≤ λ1 ≤ λ2 summing to 1 (§4.3); all zero for coincident points.
  Vec3d values = Vec3d::Zero();
  // Unit eigenvectors e0, e1, e2 as columns, a right-handed frame.
  Eigen::Matrix3d vectors = Eigen::Matrix3d::Identity();
  // Sum of the raw eigenvalues: the mean squared distance to the mean (units²).
  double spread = 0;
  uint32_t count = 0;

  Vec3d e0() const { return vectors.col(0); }
  Vec3d e1() const { return vectors.col(1); }
  Vec3d e2() const { return vectors.col(2); }
  double l0() const { return values[0]; }
  double l1() const { return values[1]; }
  double l2() const { return values[2]; }
};

// Mean, covariance (divided by n) and its eigen-system, in double precision.
// REQUIRES: !points.empty().
EigenSystem AnalyzePoints(std::span<const Vec3f> points);

// Accumulates first and second moments of points in several spans, then solves once; used when
// a leaf borrows its neighbours' points.
class MomentAccumulator {
 public:
  // Moments are taken about `origin` (any point near the data) to keep precision.
  explicit MomentAccumulator(const Vec3d& origin) : origin_(origin) {}
  void Add(std::span<const Vec3f> points);
  uint32_t count() const { return count_; }
  // REQUIRES: count() > 0.
  EigenSystem Solve() const;

 private:
  Vec3d origin_;
  Vec3d sum_ = Vec3d::Zero();
  Eigen::Matrix3d sum_outer_ = Eigen::Matrix3d::Zero();
  uint32_t count_ = 0;
};

}  // namespace pcm
