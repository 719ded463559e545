// Synthetic surfaces for feature tests: planes, creases and corners sampled with a fixed seed.
#pragma once

#include <vector>

#include "core/base/random.h"
#include "core/geometry/point_batch.h"

namespace pcm::testing {

inline float U(Rng& rng) { return static_cast<float>(rng.Uniform()); }

// Points on the tilted plane z = 0.3 x + 0.1 y over [0, 1]².
inline std::vector<Vec3f> PlanePoints(size_t n, Rng& rng) {
  std::vector<Vec3f> out;
  for (size_t i = 0; i < n; ++i) {
    const float x = U(rng), y = U(rng);
    out.emplace_back(x, y, 0.3f * x + 0.1f * y);
  }
  return out;
}

// A convex 90° crease along z: the faces x = 0 (y ∈ [0, h]) and y = 0 (x ∈ [0, h]).
inline std::vector<Vec3f> CreasePoints(size_t n, float h, Rng& rng) {
  std::vector<Vec3f> out;
  for (size_t i = 0; i < n; ++i) {
    const float s = h * U(rng), z = h * U(rng) - h / 2;
    out.push_back(i % 2 ? Vec3f(0, s, z) : Vec3f(s, 0, z));
  }
  return out;
}

// A cube's corner at the origin: three quarter-squares of side h on x = 0, y = 0, z = 0.
inline std::vector<Vec3f> CornerPoints(size_t n, float h, Rng& rng) {
  std::vector<Vec3f> out;
  for (size_t i = 0; i < n; ++i) {
    const float a = h * U(rng), b = h * U(rng);
    switch (i % 3) {
      case 0:
        out.emplace_back(0, a, b);
        break;
      case 1:
        out.emplace_back(a, 0, b);
        break;
      default:
        out.emplace_back(a, b, 0);
        break;
    }
  }
  return out;
}

}  // namespace pcm::testing
