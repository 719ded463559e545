// PNG output of rendered images (libpng, 8-bit RGB, no interlacing).
#pragma once

#include <string>

#include "core/base/status.h"
#include "core/render/image.h"

namespace pcm {

// The PNG file of `image` as bytes (e.g. for sending over the wire). Fails with
// INVALID_ARGUMENT for an empty image and INTERNAL when libpng reports an error.
Result<std::string> EncodePng(const Image& image);

// Writes `image` as a PNG file at `path`, replacing any file there. The bytes go to a temporary
// file beside `path` (core/base/temp_output.h, mode 0644) that is renamed onto `path` only when
// complete, so a failure leaves no partial or temporary file and an existing file unchanged; those
// that killed runs left beside `path` are removed first.
// Fails as EncodePng does, or with the errno's code (NOT_FOUND for a missing directory,
// PERMISSION_DENIED, RESOURCE_EXHAUSTED for a full disk, FAILED_PRECONDITION when `path` is a
// directory, ...) and a message naming the path.
Status WritePng(const Image& image, const std::string& path);

}  // namespace pcm
