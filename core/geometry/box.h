// Axis-aligned bounding boxes.
#pragma once

#include <limits>
#include <span>

#include "core/geometry/point_batch.h"

namespace pcm {

struct Box3f {
  Vec3f min = Vec3f::Constant(std::numeric_limits<float>::infinity());
  Vec3f max = Vec3f::Constant(-std::numeric_limits<float>::infinity());

  bool IsEmpty() const { return !(min.x() <= max.x()); }
  void Extend(const Vec3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void Extend(const Box3f& other) {
    min = min.cwiseMin(other.min);
    max = max.cwiseMax(other.max);
  }
  // Zero for an empty box.
  Vec3f Extent() const { return IsEmpty() ? Vec3f::Zero() : Vec3f(max - min); }
  float Diagonal() const { return Extent().norm(); }
  bool Contains(const Vec3f& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

Box3f BoundingBox(std::span<const Vec3f> points);

}  // namespace pcm
