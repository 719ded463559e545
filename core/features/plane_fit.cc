#include "core/features/plane_fit.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

namespace pcm {
namespace {

// Smallest interior angle of a triangle, as a cosine bound check: true when all angles exceed
// `min_angle` (thesis §4.4.4 asks for interior angles above 30°; we accept a little less).
bool WellShaped(const Vec3d& a, const Vec3d& b, const Vec3d& c, double min_cos_limit) {
  const Vec3d ab = (b - a).normalized(), ac = (c - a).normalized(), bc = (c - b).normalized();
  return ab.dot(ac) < min_cos_limit && (-ab).dot(bc) < min_cos_limit && ac.dot(bc) < min_cos_limit;
}

struct Candidate {
  Plane plane;
  uint32_t inliers = 0;  // within the tolerance
  uint32_t exact = 0;    // within a quarter of it: a plane through one face, not across two
  double cost = std::numeric_limits<double>::infinity();  // MSAC: Σ min(d², tolerance²)

  bool BetterThan(const Candidate& other) const {
    return exact != other.exact ? exact > other.exact : cost < other.cost;
  }
};

bool TooParallel(const PlaneFit& fit, const Vec3d& normal, double max_abs_cos) {
  for (int k = 0; k < fit.plane_count; ++k) {
    if (std::abs(fit.planes[k].normal.dot(normal)) > max_abs_cos) return true;
  }
  return false;
}

void Score(std::span<const Vec3f> points, const std::vector<uint32_t>& remaining, double tolerance,
           Candidate& c) {
  c.inliers = 0;
  c.exact = 0;
  c.cost = 0;
  const double cap = tolerance * tolerance;
  for (uint32_t i : remaining) {
    const double d = c.plane.SignedDistance(points[i].cast<double>());
    c.inliers += d * d <= cap;
    c.exact += d * d <= cap / 16;
    c.cost += std::min(d * d, cap);
  }
}

// Indices of the `k` points of `remaining` nearest to point `from` (excluding it), nearest first
// (ties: the smaller index). Each distance is computed once, into a sorted list of the best.
void NearestOf(std::span<const Vec3f> points, const std::vector<uint32_t>& remaining, uint32_t from,
               size_t k, std::vector<uint32_t>& out) {
  constexpr size_t kMaxK = 16;
  assert(k <= kMaxK);
  std::array<std::pair<float, uint32_t>, kMaxK> best;  // (squared distance, index), ascending
  size_t size = 0;
  const Vec3f& p = points[from];
  for (uint32_t i : remaining) {
    if (i == from) continue;
    const std::pair<float, uint32_t> candidate{(points[i] - p).squaredNorm(), i};
    if (size == k && !(candidate < best[k - 1])) continue;
    size_t at = size < k ? size++ : k - 1;
    for (; at > 0 && candidate < best[at - 1]; --at) best[at] = best[at - 1];
    best[at] = candidate;
  }
  out.resize(size);
  for (size_t j = 0; j < size; ++j) out[j] = best[j].second;
}

// RANSAC with local triangles (a random point and two of its nearest neighbours, which lie on
// its own face far more often than random picks), scored by points near the plane, then MSAC.
Candidate BestRandomPlane(std::span<const Vec3f> points, const std::vector<uint32_t>& remaining,
                          const PlaneFit& fit, const PlaneFitOptions& options, Rng& rng) {
  const double max_abs_cos = std::cos(options.min_angle_degrees * std::numbers::pi / 180);
  const double min_cos_limit = std::cos(20 * std::numbers::pi / 180);
  Candidate best;
  std::vector<uint32_t> near;
  for (int it = 0; it < options.iterations; ++it) {
    const uint32_t i = remaining[rng.Below(remaining.size())];
    NearestOf(points, remaining, i, 8, near);
    if (near.size() < 2) break;
    const uint32_t j = near[rng.Below(near.size())];
    const uint32_t k = near[rng.Below(near.size())];
    if (j == k) continue;
    const Vec3d a = points[i].cast<double>(), b = points[j].cast<double>(),
                c = points[k].cast<double>();
    if (!WellShaped(a, b, c, min_cos_limit)) continue;
    const Vec3d normal = (b - a).cross(c - a).normalized();
    if (!normal.allFinite() || TooParallel(fit, normal, max_abs_cos)) continue;
    Candidate candidate{Plane{normal, (a + b + c) / 3}};
    Score(points, remaining, options.tolerance, candidate);
    if (candidate.BetterThan(best)) best = candidate;
  }
  return best;
}

}  // namespace

PlaneFit FitPlanes(std::span<const Vec3f> points, const PlaneFitOptions& options, Rng& rng) {
  assert(options.tolerance > 0);
  PlaneFit fit;
  fit.point_count = static_cast<uint32_t>(points.size());
  std::vector<uint32_t> remaining(points.size());
  for (uint32_t i = 0; i < remaining.size(); ++i) remaining[i] = i;
  const uint32_t min_inliers =
      std::max<uint32_t>(3, static_cast<uint32_t>(std::ceil(options.min_share * points.size())));
  while (fit.plane_count < std::min(options.max_planes, 3) && remaining.size() >= 3) {
    Candidate best = BestRandomPlane(points, remaining, fit, options, rng);
    if (best.inliers < min_inliers) break;
    const Plane plane = best.plane;
    std::vector<uint32_t> rest;
    uint32_t taken = 0;
    for (uint32_t i : remaining) {
      if (std::abs(plane.SignedDistance(points[i].cast<double>())) <= options.tolerance) {
        ++taken;
      } else {
        rest.push_back(i);
      }
    }
    if (taken < min_inliers) break;
    fit.planes[fit.plane_count] = plane;
    fit.inliers[fit.plane_count] = taken;
    ++fit.plane_count;
    remaining = std::move(rest);
  }
  // Final assignment: each point to its nearest plane within tolerance, so that the order in
  // which planes were found does not decide the shares of points near shared edges.
  fit.inliers = {0, 0, 0};
  if (fit.plane_count == 0) return fit;
  for (const Vec3f& p : points) {
    const Vec3d q = p.cast<double>();
    const int k = NearestPlane(fit, q);
    if (std::abs(fit.planes[k].SignedDistance(q)) <= options.tolerance) ++fit.inliers[k];
  }
  return fit;
}

int NearestPlane(const PlaneFit& fit, const Vec3d& p) {
  assert(fit.plane_count > 0);
  int best = 0;
  double best_distance = std::abs(fit.planes[0].SignedDistance(p));
  for (int k = 1; k < fit.plane_count; ++k) {
    const double d = std::abs(fit.planes[k].SignedDistance(p));
    if (d < best_distance) {
      best = k;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace pcm
