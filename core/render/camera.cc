#include "core/render/camera.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace pcm {

const char* ViewName(View view) {
  switch (view) {
    case View::kFront:
      return "front";
    case View::kSide:
      return "side";
    case View::kTop:
      return "top";
    case View::kIso:
      return "iso";
  }
  return "?";
}

const char* UpAxisName(UpAxis up) { return up == UpAxis::kZ ? "z" : "y"; }

OrthoCamera CameraFrame(View view, UpAxis up) {
  // The frame in Z-up coordinates first.
  Vec3f toward = Vec3f::UnitZ();
  switch (view) {
    case View::kFront:
      toward = Vec3f(0, -1, 0);
      break;
    case View::kSide:
      toward = Vec3f(1, 0, 0);
      break;
    case View::kTop:
      toward = Vec3f(0, 0, 1);
      break;
    case View::kIso:
      toward = Vec3f(1, -1, 1).normalized();
      break;
  }
  const Vec3f right =
      view == View::kTop ? Vec3f(1, 0, 0) : Vec3f(Vec3f::UnitZ().cross(toward).normalized());
  const Vec3f screen_up = toward.cross(right);
  // Y-up world: (x, y, z) maps to the Z-up frame as (x, -z, y), a rotation; so a Z-up frame
  // vector w corresponds to the world vector (w.x, w.z, -w.y).
  auto to_world = [up](const Vec3f& w) {
    return up == UpAxis::kZ ? w : Vec3f(w.x(), w.z(), -w.y());
  };
  OrthoCamera camera;
  camera.right = to_world(right);
  camera.up = to_world(screen_up);
  camera.toward = to_world(toward);
  return camera;
}

OrthoCamera FitCamera(std::span<const PointBatch* const> clouds, View view, UpAxis up,
                      const Viewport& viewport) {
  assert(viewport.width > 0 && viewport.height > 0);
  OrthoCamera camera = CameraFrame(view, up);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float u_min = kInf, u_max = -kInf, v_min = kInf, v_max = -kInf;
  float d_min = kInf, d_max = -kInf;
  for (const PointBatch* cloud : clouds) {
    assert(cloud != nullptr);
    for (const Vec3f& p : cloud->positions()) {
      if (!p.allFinite()) continue;
      const float u = camera.right.dot(p), v = camera.up.dot(p), d = camera.toward.dot(p);
      u_min = std::min(u_min, u);
      u_max = std::max(u_max, u);
      v_min = std::min(v_min, v);
      v_max = std::max(v_max, v);
      d_min = std::min(d_min, d);
      d_max = std::max(d_max, d);
    }
  }
  assert(u_min <= u_max && "FitCamera needs a finite point");
  const float du = u_max - u_min, dv = v_max - v_min;
  float scale = std::min(du > 0 ? viewport.width / du : kInf, dv > 0 ? viewport.height / dv : kInf);
  if (!std::isfinite(scale)) scale = std::min(viewport.width, viewport.height);
  camera.scale = scale;
  camera.center_u = 0.5f * (u_min + u_max);
  camera.center_v = 0.5f * (v_min + v_max);
  camera.center_x = viewport.x0 + 0.5f * viewport.width;
  camera.center_y = viewport.y0 + 0.5f * viewport.height;
  camera.depth_min = d_min;
  camera.depth_max = d_max;
  return camera;
}

}  // namespace pcm
