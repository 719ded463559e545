#include "core/render/png.h"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <system_error>

#include "core/base/temp_output.h"

namespace pcm {

namespace {

Status ErrnoError(const std::string& path, const std::string& what, int error_number) {
  return Status(
      StatusCodeForErrno(error_number),
      path + ": " + what + ": " + std::error_code(error_number, std::generic_category()).message());
}

// Writes all of `bytes` to `fd`, retrying short writes and EINTR; returns 0 or an errno.
int WriteAll(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += size_t(n);
  }
  return 0;
}

}  // namespace

Result<std::string> EncodePng(const Image& image) {
  if (image.empty()) {
    return InvalidArgumentError("cannot encode an empty image (" + std::to_string(image.width()) +
                                "x" + std::to_string(image.height()) + ") as PNG");
  }
  const png_int_32 stride = png_int_32(image.width()) * 3;
  // Renders are mostly background and compress well: start with a quarter of the raw size and
  // grow once to what libpng asks for if that is too small.
  std::string bytes(image.pixels().size() / 4 + 4096, '\0');
  for (int attempt = 0; attempt < 2; ++attempt) {
    // libpng's simplified API reports errors through png_image::message, not longjmp.
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    png.width = png_uint_32(image.width());
    png.height = png_uint_32(image.height());
    png.format = PNG_FORMAT_RGB;
    png_alloc_size_t size = bytes.size();
    const int ok = png_image_write_to_memory(&png, bytes.data(), &size, 0, image.pixels().data(),
                                             stride, nullptr);
    png_image_free(&png);
    if (ok) {
      bytes.resize(size);
      return bytes;
    }
    if (size <= bytes.size()) {
      return InternalError(std::string("libpng cannot encode the PNG: ") + png.message);
    }
    bytes.assign(size, '\0');
  }
  return InternalError("libpng asked for a larger PNG buffer twice");
}

Status WritePng(const Image& image, const std::string& path) {
  PCM_ASSIGN_OR_RETURN(const std::string bytes, EncodePng(image));
  SweepTempOutputs(path);
  std::string temp_path = TempOutputPattern(path);
  const int fd = ::mkostemp(temp_path.data(), O_CLOEXEC);
  if (fd < 0) return ErrnoError(path, "cannot create temporary file " + temp_path, errno);
  // mkstemp creates the file 0600; a picture is an ordinary file.
  (void)::fchmod(fd, 0644);
  int error = WriteAll(fd, bytes);
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temp_path.c_str());
    return ErrnoError(path, "cannot write temporary file " + temp_path, error);
  }
  if (::rename(temp_path.c_str(), path.c_str()) != 0) {
    error = errno;
    ::unlink(temp_path.c_str());
    return ErrnoError(path, "cannot rename " + temp_path + " onto it", error);
  }
  return Status::Ok();
}

}  // namespace pcm
