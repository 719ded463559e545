// Georeferenced coordinates (x ≈ 500 000 m, y ≈ 4 500 000 m) in float lose centimetres: a float's
// step at 4 500 000 is 0.5 m. So a cloud's positions are float offsets from a cloud-wide double
// origin (CloudInfo::origin), chosen by the reader from the first point and added back by the
// writer, which then writes double coordinates.
#pragma once

#include <cmath>
#include <span>

#include "core/geometry/point_batch.h"

namespace pcm {

// Below this magnitude a float's step is at most 2^-11 (half a millimetre in metres): such
// coordinates are kept as they are.
inline constexpr double kPlainCoordinateLimit = 4096;

// The origin for a cloud whose first point is `first`: zero when every coordinate is below
// kPlainCoordinateLimit in magnitude (or one is not finite), so clouds of ordinary coordinates
// are read and written exactly as before; else `first` rounded to whole units on every axis, so
// that a cloud moved by whole units has the same offsets (and so the same results) as before.
inline Vec3d OriginFor(const Vec3d& first) {
  if (!first.allFinite() || first.cwiseAbs().maxCoeff() < kPlainCoordinateLimit) {
    return Vec3d::Zero();
  }
  return first.array().round().matrix();
}

// Moves offsets from origin `from` to origin `to` (the same absolute points), in double.
inline void Rebase(std::span<Vec3f> positions, const Vec3d& from, const Vec3d& to) {
  if (from == to) return;
  const Vec3d shift = from - to;
  for (Vec3f& p : positions) p = (p.cast<double>() + shift).cast<float>();
}

}  // namespace pcm
