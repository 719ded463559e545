// An 8-bit RGB raster: what the renderer draws into and the PNG writer encodes.
#pragma once

#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

namespace pcm {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// Row-major pixels, top row first, 3 bytes (R, G, B) a pixel. Copyable: it is one buffer.
class Image {
 public:
  Image() = default;
  // REQUIRES: width >= 0, height >= 0.
  Image(int width, int height, Rgb fill);

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }

  // REQUIRES: 0 <= x < width(), 0 <= y < height().
  Rgb at(int x, int y) const {
    const uint8_t* p = &pixels_[Offset(x, y)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb color) {
    uint8_t* p = &pixels_[Offset(x, y)];
    p[0] = color.r;
    p[1] = color.g;
    p[2] = color.b;
  }
  // Fills the rectangle [x0, x1) × [y0, y1), clipped to the image.
  void FillRect(int x0, int y0, int x1, int y1, Rgb color);

  // width() * height() * 3 bytes; row y starts at byte y * width() * 3.
  std::span<const uint8_t> pixels() const { return pixels_; }
  std::span<uint8_t> pixels() { return pixels_; }

 private:
  size_t Offset(int x, int y) const {
    assert(x >= 0 && x < width_ && y >= 0 && y < height_);
    return (size_t(y) * size_t(width_) + size_t(x)) * 3;
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<uint8_t> pixels_;
};

}  // namespace pcm
