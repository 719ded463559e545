// Unit normals on a square grid: the octahedral map (Meyer et al., "On floating-point normal
// vectors", 2010) folds the sphere onto [-1, 1]^2, which is quantised to 2^bits steps an axis.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/geometry/point_batch.h"

namespace pcm::codec {

struct OctCell {
  uint32_t u = 0, v = 0;
  friend bool operator==(const OctCell&, const OctCell&) = default;
};

// The cell of unit normal `n`. REQUIRES: 1 <= bits <= 16, n finite and not zero.
inline OctCell OctQuantize(const Vec3f& n, int bits) {
  const double l1 = std::abs(n.x()) + std::abs(n.y()) + std::abs(n.z());
  double u = n.x() / l1, v = n.y() / l1;
  if (n.z() < 0) {
    const double fu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1);
    const double fv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = fu;
    v = fv;
  }
  const double top = double((1u << bits) - 1);
  auto cell = [&](double t) {
    const double q = std::round((t + 1) * 0.5 * top);
    return static_cast<uint32_t>(std::clamp(q, 0.0, top));
  };
  return {cell(u), cell(v)};
}

// The unit normal at the centre of `cell`.
inline Vec3f OctNormal(OctCell cell, int bits) {
  const double top = double((1u << bits) - 1);
  double u = cell.u / top * 2 - 1, v = cell.v / top * 2 - 1;
  const double z = 1 - std::abs(u) - std::abs(v);
  if (z < 0) {
    const double fu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1);
    const double fv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = fu;
    v = fv;
  }
  // In a stated order, so that any decoder gets the same bits.
  const double length = std::sqrt(u * u + v * v + z * z);
  return Vec3f(float(u / length), float(v / length), float(z / length));
}

}  // namespace pcm::codec
