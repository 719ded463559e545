#include "core/render/shading.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace pcm {

namespace {

uint8_t ToByte(float value) { return uint8_t(std::lround(std::clamp(value, 0.0f, 255.0f))); }

}  // namespace

Rgb FeatureColor(Feature feature) {
  switch (feature) {
    case Feature::kFlat:
      return kFlatColor;
    case Feature::kCrease:
      return kCreaseColor;
    case Feature::kCorner:
      return kCornerColor;
  }
  return kFlatColor;
}

Rgb HeightColor(float t) {
  // Five stops of matplotlib's viridis.
  static constexpr Rgb kStops[] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  constexpr int kSegments = int(std::size(kStops)) - 1;
  const float x = (t > 0 ? std::min(t, 1.0f) : 0.0f) * kSegments;
  const int i = std::min(int(x), kSegments - 1);
  const float f = x - float(i);
  const Rgb a = kStops[i], b = kStops[i + 1];
  return {ToByte(a.r + (b.r - a.r) * f), ToByte(a.g + (b.g - a.g) * f),
          ToByte(a.b + (b.b - a.b) * f)};
}

Rgb NormalColor(const Vec3f& normal) {
  const float length = normal.norm();
  if (!(length > 0) || !std::isfinite(length)) return {128, 128, 128};
  const Vec3f n = normal / length;
  return {ToByte((n.x() + 1) * 127.5f), ToByte((n.y() + 1) * 127.5f), ToByte((n.z() + 1) * 127.5f)};
}

Lambert::Lambert(const OrthoCamera& camera)
    : toward_(camera.toward),
      light_((-0.4f * camera.right + 0.55f * camera.up + 0.75f * camera.toward).normalized()) {}

float Lambert::Intensity(const Vec3f& normal) const {
  const float length = normal.norm();
  if (!(length > 0) || !std::isfinite(length)) return 1;
  float cosine = normal.dot(light_) / length;
  if (normal.dot(toward_) < 0) cosine = -cosine;  // the side facing the viewer
  return kAmbient + (1 - kAmbient) * std::max(0.0f, cosine);
}

float DepthIntensity(float depth, const OrthoCamera& camera) {
  const float range = camera.depth_max - camera.depth_min;
  const float t = range > 0 ? (depth - camera.depth_min) / range : 1.0f;
  return 0.45f + 0.55f * std::clamp(t, 0.0f, 1.0f);
}

Rgb Scaled(Rgb color, float intensity) {
  const float k = std::clamp(intensity, 0.0f, 1.0f);
  return {ToByte(color.r * k), ToByte(color.g * k), ToByte(color.b * k)};
}

}  // namespace pcm
