// Brute-force references and small random clouds for the compare tests.
#pragma once

#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/point_batch.h"

namespace pcm::testing {

// `n` points uniform in the box [0, size]³, from `seed` (printed, so a failure can be replayed).
inline std::vector<Vec3f> RandomPoints(size_t n, uint64_t seed, float size = 1.0f) {
  std::printf("random cloud: %zu points, seed %llu\n", n, static_cast<unsigned long long>(seed));
  Rng rng(seed);
  std::vector<Vec3f> out(n);
  for (Vec3f& p : out) {
    p = Vec3f(static_cast<float>(rng.Uniform()), static_cast<float>(rng.Uniform()),
              static_cast<float>(rng.Uniform())) *
        size;
  }
  return out;
}

inline PointBatch Batch(std::span<const Vec3f> points) {
  PointBatch out;
  for (const Vec3f& p : points) out.Append(p);
  return out;
}

struct BruteNearest {
  uint32_t index = 0;
  double distance_sq = std::numeric_limits<double>::infinity();
};

inline BruteNearest BruteForceNearest(const Vec3f& q, std::span<const Vec3f> targets) {
  BruteNearest best;
  for (size_t j = 0; j < targets.size(); ++j) {
    const double d = (q.cast<double>() - targets[j].cast<double>()).squaredNorm();
    if (d < best.distance_sq) best = {static_cast<uint32_t>(j), d};
  }
  return best;
}

}  // namespace pcm::testing
