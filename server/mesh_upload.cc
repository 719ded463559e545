#include "server/mesh_upload.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace pcm::server {
namespace {

Status SystemError(const char* what, const std::filesystem::path& path, int error_number) {
  return {
      StatusCodeForErrno(error_number),
      fmt::format("work dir: cannot {} {}: {}", what, path.string(), std::strerror(error_number))};
}

// `text` without every occurrence of `prefix`.
std::string Without(std::string text, const std::string& prefix) {
  for (size_t at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at)) {
    text.erase(at, prefix.size());
  }
  return text;
}

}  // namespace

Status MeshUpload::CheckFormat(const std::string& format) {
  if (format == "off" || format == "ply") return Status::Ok();
  return InvalidArgumentError(fmt::format(
      "header: mesh_format '{}' is not a mesh format: expected off or ply (empty: no mesh)",
      format.substr(0, 40)));
}

Result<std::unique_ptr<MeshUpload>> MeshUpload::Create(const std::filesystem::path& dir,
                                                       const std::string& format) {
  std::filesystem::path path = dir / ("mesh." + format);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return SystemError("create", path, errno);
  return std::unique_ptr<MeshUpload>(new MeshUpload(std::move(path), fd));
}

MeshUpload::~MeshUpload() {
  if (fd_ >= 0) ::close(fd_);
}

Status MeshUpload::Append(std::string_view piece) {
  if (piece.size() > kMaxPieceBytes) {
    return InvalidArgumentError(
        fmt::format("mesh_chunk {} has {} bytes; a piece holds at most {} (1 MiB)", pieces_,
                    piece.size(), kMaxPieceBytes));
  }
  if (bytes_ + piece.size() > kMaxBytes) {
    return InvalidArgumentError(
        fmt::format("mesh_chunk {} brings the mesh to {} bytes, over the limit of {} (256 MiB)",
                    pieces_, bytes_ + piece.size(), kMaxBytes));
  }
  ++pieces_;
  bytes_ += piece.size();
  while (!piece.empty()) {
    const ssize_t written = ::write(fd_, piece.data(), piece.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return SystemError("write", path_, errno);
    }
    piece.remove_prefix(static_cast<size_t>(written));
  }
  return Status::Ok();
}

Status MeshUpload::Close() {
  const int fd = fd_;
  fd_ = -1;
  if (fd >= 0 && ::close(fd) != 0) return SystemError("close", path_, errno);
  return Status::Ok();
}

Result<TriangleMesh> MeshUpload::Read() {
  PCM_RETURN_IF_ERROR(Close());
  Result<TriangleMesh> mesh = ReadMesh(path_.string());
  if (!mesh.ok()) {
    return InvalidArgumentError(
        Without(mesh.status().message(), path_.parent_path().string() + "/"));
  }
  return mesh;
}

}  // namespace pcm::server
