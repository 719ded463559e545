// The orthographic camera of the renderer: view directions and the fit to a set of clouds.
#pragma once

#include <cstdint>
#include <span>

#include "core/geometry/point_batch.h"

namespace pcm {

// Where the camera looks from, with the world's up axis pointing up on screen (except kTop):
//   front: from -Y toward +Y, X to the right   (Z up; with Y up: from +Z, X to the right)
//   side:  from +X toward -X, Y to the right   (Z up; with Y up: from +X, -Z to the right)
//   top:   from above, X to the right and Y up on screen (Y up: -Z up on screen)
//   iso:   from the front-right-above diagonal (1, -1, 1) of the Z-up frame
enum class View : uint8_t { kFront = 0, kSide = 1, kTop = 2, kIso = 3 };
const char* ViewName(View view);  // "front", ...

// Which world axis is "up". Scanned and GIS data are usually Z-up; meshes such as the Stanford
// bunny are Y-up.
enum class UpAxis : uint8_t { kZ = 0, kY = 1 };
const char* UpAxisName(UpAxis up);  // "z", "y"

// A pixel rectangle [x0, x0 + width) × [y0, y0 + height); y grows downward.
struct Viewport {
  float x0 = 0;
  float y0 = 0;
  float width = 0;
  float height = 0;
};

// A point on screen: pixel coordinates (y down) and depth in world units, larger = nearer.
struct ScreenPoint {
  float x = 0;
  float y = 0;
  float depth = 0;
};

// Orthographic projection. `right`, `up` and `toward` (pointing from the scene to the viewer) are
// an orthonormal right-handed frame in world coordinates; `scale` is pixels per world unit.
struct OrthoCamera {
  Vec3f right = Vec3f::UnitX();
  Vec3f up = Vec3f::UnitY();
  Vec3f toward = Vec3f::UnitZ();
  float scale = 1;
  // The world point (its right/up components) that lands on pixel `center_x`, `center_y`.
  float center_u = 0;
  float center_v = 0;
  float center_x = 0;
  float center_y = 0;
  // Depth range of the points the camera was fitted to (for depth cueing).
  float depth_min = 0;
  float depth_max = 0;

  ScreenPoint Project(const Vec3f& p) const {
    return {center_x + (right.dot(p) - center_u) * scale, center_y - (up.dot(p) - center_v) * scale,
            toward.dot(p)};
  }
};

// The camera frame of `view` (scale 1, centred on the origin).
OrthoCamera CameraFrame(View view, UpAxis up);

// The camera of `view` that fits the finite points of all `clouds` into `viewport`, centred,
// with the same scale on both axes (pixels are square). A single point or a cloud without extent
// on screen gets a scale as if its extent were 1 world unit. REQUIRES: no null pointer, the
// viewport has positive size, and at least one finite point in the clouds. O(total points).
OrthoCamera FitCamera(std::span<const PointBatch* const> clouds, View view, UpAxis up,
                      const Viewport& viewport);

}  // namespace pcm
