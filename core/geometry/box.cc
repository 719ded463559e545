#include "core/geometry/box.h"

namespace pcm {

Box3f BoundingBox(std::span<const Vec3f> points) {
  Box3f box;
  for (const Vec3f& p : points) box.Extend(p);
  return box;
}

}  // namespace pcm
