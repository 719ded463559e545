#include "core/render/image.h"

#include <algorithm>

namespace pcm {

Image::Image(int width, int height, Rgb fill) : width_(width), height_(height) {
  assert(width >= 0 && height >= 0);
  pixels_.resize(size_t(width) * size_t(height) * 3);
  FillRect(0, 0, width, height, fill);
}

void Image::FillRect(int x0, int y0, int x1, int y1, Rgb color) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_);
  y1 = std::min(y1, height_);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) set(x, y, color);
  }
}

}  // namespace pcm
