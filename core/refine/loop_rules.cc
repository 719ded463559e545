#include "core/refine/loop_rules.h"

#include <cmath>
#include <numbers>

namespace pcm {

Vec3d LoopEdgePoint(const Vec3d& c, const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  return 0.375 * (c + p) + 0.125 * (a + b);
}

Vec3d MidEdgePoint(const Vec3d& c, const Vec3d& p) { return 0.5 * (c + p); }

double WarrenBeta(int valence) { return valence > 3 ? 3.0 / (8.0 * valence) : 3.0 / 16.0; }

Vec3d LoopVertexPoint(const Vec3d& c, std::span<const Vec3d> ring) {
  const int k = static_cast<int>(ring.size());
  const double beta = WarrenBeta(k);
  Vec3d sum = Vec3d::Zero();
  for (const Vec3d& p : ring) sum += p;
  return (1.0 - k * beta) * c + beta * sum;
}

Vec3d LoopCreaseVertexPoint(const Vec3d& c, const Vec3d& a, const Vec3d& b) {
  return 0.75 * c + 0.125 * (a + b);
}

double BiermannGamma(double theta) { return 0.5 - 0.25 * std::cos(theta); }

double SectorTheta(int triangles, bool corner, double alpha, bool concave) {
  const double k = triangles > 0 ? triangles : 1;
  if (!corner) return std::numbers::pi / k;
  return (concave ? std::numbers::pi - alpha : alpha) / k;
}

Vec3d CreaseAdjacentEdgePoint(const Vec3d& v, const Vec3d& w, const Vec3d& a, const Vec3d& b,
                              double theta) {
  const double gamma = BiermannGamma(theta);
  return (0.75 - gamma) * v + gamma * w + 0.125 * (a + b);
}

}  // namespace pcm
