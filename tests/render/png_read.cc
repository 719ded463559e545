#include "tests/render/png_read.h"

#include <png.h>

namespace pcm::testing {

Result<Image> ReadPng(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    return InvalidArgumentError(path + ": " + png.message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(int(png.width), int(png.height), Rgb{});
  if (!png_image_finish_read(&png, nullptr, image.pixels().data(), 0, nullptr)) {
    std::string message = png.message;
    png_image_free(&png);
    return InvalidArgumentError(path + ": " + message);
  }
  return image;
}

int CountNot(const Image& image, Rgb background, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) n += image.at(x, y) != background;
  }
  return n;
}

}  // namespace pcm::testing
