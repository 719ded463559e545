// Robust fitting of up to three planes to a small point set (a leaf): sequential RANSAC with a
// seeded generator, scored by MSAC.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/point_batch.h"

namespace pcm {

struct Plane {
  Vec3d normal = Vec3d::UnitZ();  // unit
  Vec3d point = Vec3d::Zero();    // a point on the plane (the inliers' mean)
  double SignedDistance(const Vec3d& p) const { return normal.dot(p - point); }
};

struct PlaneFitOptions {
  double tolerance = 0;  // inlier distance, in the points' units. REQUIRES: > 0
  int max_planes = 3;
  int iterations = 48;  // random triangles tried per plane
  // A plane must hold at least this share of the points (and at least 3 points).
  double min_share = 0.1;
  // Planes whose normals are closer than this to parallel count as one plane.
  double min_angle_degrees = 20;
};

struct PlaneFit {
  std::array<Plane, 3> planes;
  int plane_count = 0;
  std::array<uint32_t, 3> inliers = {0, 0, 0};  // points assigned to each plane
  uint32_t point_count = 0;

  double Share(int plane) const {
    return point_count == 0 ? 0.0 : static_cast<double>(inliers[plane]) / point_count;
  }
};

// Finds planes one after another, each among the points no earlier plane took.
PlaneFit FitPlanes(std::span<const Vec3f> points, const PlaneFitOptions& options, Rng& rng);

// Index of the plane nearest to p. REQUIRES: fit.plane_count > 0.
int NearestPlane(const PlaneFit& fit, const Vec3d& p);

}  // namespace pcm
