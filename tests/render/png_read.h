// Test helper: decodes a PNG file with libpng (independently of core/render/png.cc's encoder).
#pragma once

#include <string>

#include "core/base/status.h"
#include "core/render/image.h"

namespace pcm::testing {

// The file as 8-bit RGB (any PNG colour type is converted), or INVALID_ARGUMENT with libpng's
// message.
Result<Image> ReadPng(const std::string& path);

// The number of pixels in [x0, x1) × [y0, y1) that differ from `background`.
int CountNot(const Image& image, Rgb background, int x0, int y0, int x1, int y1);

}  // namespace pcm::testing
