// Georeferenced coordinates (x ≈ 500 000 m, y ≈ 4 500 000 m) in float lose centimetres: a float's
// step at 4 500 000 is 0.5 m. So a cloud's positions are float offsets from a cloud-wide double
// origin (CloudInfo::origin), chosen by the reader from the first point and added back by the
// writer, which then writes double coordinates.
#pragma once

#include <cmath>

#include "core/geometry/point_batch.h"

namespace pcm {

// Below this magnitude a float's step is at most 2^-11 (half a millimetre in metres): such
// coordinates are kept as they are.
inline constexpr double kPlainCoordinateLimit = 4096;

// The origin for a cloud whose first point is `first`: per axis 0 when |coordinate| is below
// kPlainCoordinateLimit (or not finite), else the coordinate rounded to a whole unit. Clouds of
// ordinary coordinates get the zero origin and are read and written exactly as before.
inline Vec3d OriginFor(const Vec3d& first) {
  Vec3d origin = Vec3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const double v = first[axis];
    if (std::isfinite(v) && std::abs(v) >= kPlainCoordinateLimit) origin[axis] = std::round(v);
  }
  return origin;
}

}  // namespace pcm
