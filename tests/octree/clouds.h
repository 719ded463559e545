// Synthetic point clouds for the octree tests. Seeds are fixed by the callers and printed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "core/geometry/point_batch.h"

namespace pcm::testing {

// n points uniform in the cube [lo, hi]^3.
inline PointBatch UniformCube(size_t n, uint64_t seed, float lo = -1.0f, float hi = 1.0f) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  PointBatch batch;
  batch.Reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const float x = u(rng), y = u(rng), z = u(rng);
    batch.Append(Vec3f(x, y, z));
  }
  return batch;
}

// n points uniform on the sphere of `radius` around `centre`.
inline PointBatch UniformSphere(size_t n, uint64_t seed, float radius = 1.0f,
                                const Vec3f& centre = Vec3f::Zero()) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  PointBatch batch;
  batch.Reserve(n);
  while (batch.size() < n) {
    const float x = g(rng), y = g(rng), z = g(rng);
    const Vec3f v(x, y, z);
    const float norm = v.norm();
    if (norm < 1e-6f) continue;
    batch.Append(centre + v * (radius / norm));
  }
  return batch;
}

}  // namespace pcm::testing
