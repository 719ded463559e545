// The renderer's colours: the feature palette, the height ramp, normal colours and shading.
#pragma once

#include "core/geometry/point_batch.h"
#include "core/render/camera.h"
#include "core/render/image.h"

namespace pcm {

// Feature palette: light grey surfaces, orange creases, blue corners (distinct also for the
// common colour-vision deficiencies).
inline constexpr Rgb kFlatColor{196, 196, 204};
inline constexpr Rgb kCreaseColor{238, 110, 20};
inline constexpr Rgb kCornerColor{30, 110, 235};
Rgb FeatureColor(Feature feature);

// The colour of t in [0, 1] (clamped; NaN counts as 0) on a viridis-like ramp, dark violet at 0
// through blue and green to yellow at 1.
Rgb HeightColor(float t);

// A unit normal as a colour, each component mapped from [-1, 1] to [0, 255] (the usual normal
// map); a zero or non-finite normal is mid grey.
Rgb NormalColor(const Vec3f& normal);

// Lambert shading from a fixed light at the viewer's upper left, in [kAmbient, 1]. The normal is
// flipped to face the viewer first, so unoriented normals shade the same as oriented ones. A zero
// or non-finite normal gets 1.
inline constexpr float kAmbient = 0.3f;
class Lambert {
 public:
  explicit Lambert(const OrthoCamera& camera);
  float Intensity(const Vec3f& normal) const;

 private:
  Vec3f toward_;
  Vec3f light_;
};

// Depth cueing for clouds without normals: 1 at the camera's nearest depth, 0.45 at its
// farthest.
float DepthIntensity(float depth, const OrthoCamera& camera);

// `color` with every channel multiplied by `intensity` (clamped to [0, 1]).
Rgb Scaled(Rgb color, float intensity);

}  // namespace pcm
