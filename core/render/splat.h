// Point splatting: the local point spacing that sizes each splat, and a depth-buffered canvas.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/render/image.h"

namespace pcm {

// The local spacing of a surface sample around each point, in world units: sqrt(area / points)
// of the surface near the point, estimated by counting points in the 3 × 3 × 3 voxels around
// the point's voxel. The voxel size is the coarsest of bounding-box extent / {128, 64, ..., 4}
// that still gives the average point at least 20 neighbours in its 27 voxels, so a sparse
// (e.g. simplified) cloud gets proportionally larger spacings and a cloud whose density varies
// gets larger splats where it is sparse. Non-finite points, and every point of a cloud with
// fewer than two finite points or no extent, get 0. Deterministic; O(n + 128³) time and memory;
// runs parallel steps in the caller's TBB arena.
std::vector<float> EstimateSpacing(std::span<const Vec3f> positions);

// One point to draw: a disc on screen (pixels, y down) at a constant depth (larger = nearer).
struct Splat {
  float x = 0;
  float y = 0;
  float depth = 0;
  float radius = 0;
  Rgb color;
};

// What SplatCanvas::DrawAll draws: splats made on demand, so that no array of all of them is
// needed. Both functions are called from several threads at once and must be deterministic.
class SplatSource {
 public:
  virtual ~SplatSource() = default;
  virtual size_t size() const = 0;
  // Splat i without its colour; a NaN x skips the point.
  virtual Splat Place(size_t i) const = 0;
  // The colour of splat i, given its placement.
  virtual Rgb Color(size_t i, const Splat& placed) const = 0;
};

// A panel being drawn: colour and depth per pixel, initially empty (no depth).
class SplatCanvas {
 public:
  // REQUIRES: width >= 1, height >= 1.
  SplatCanvas(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }

  // Draws a disc of `radius` pixels around (x, y) (pixel centres are at half-integers) at a
  // constant `depth` (larger = nearer): each pixel whose centre lies in the disc takes `color`
  // when the disc is strictly nearer than what the pixel holds, so of equal depths the earlier
  // splat stays. The pixel holding (x, y) is always drawn (radius is raised to 1/√2). Parts
  // outside the canvas are clipped. O(radius²).
  void Draw(const Splat& splat) { DrawRows(splat, 0, height_); }

  // Draws the splats of `source` with the same result as Draw() on each in turn, in index order,
  // but in parallel (in the caller's TBB arena): Place() and Color() over chunks of points, the
  // drawing over bands of rows. O(n + covered pixels) time, O(n) memory for the splats binned
  // by band.
  void DrawAll(const SplatSource& source);
  void DrawAll(std::span<const Splat> splats);

  // Empties every pixel again.
  void Clear() { std::fill(pixels_.begin(), pixels_.end(), Pixel{}); }

  bool covered(int x, int y) const { return pixels_[Index(x, y)].depth > kEmpty; }
  Rgb color(int x, int y) const { return pixels_[Index(x, y)].color; }

  // Copies the covered pixels into `image` with this canvas's (0, 0) at (left, top); clipped.
  void CopyTo(Image& image, int left, int top) const;

 private:
  static constexpr float kEmpty = -3.0e38f;
  // Depth and colour side by side: one cache line a pixel test.
  struct Pixel {
    float depth = kEmpty;
    Rgb color;
  };

  size_t Index(int x, int y) const { return size_t(y) * size_t(width_) + size_t(x); }
  // Draw() restricted to rows [row_begin, row_end).
  void DrawRows(const Splat& splat, int row_begin, int row_end);

  int width_;
  int height_;
  std::vector<Pixel> pixels_;
};

}  // namespace pcm
