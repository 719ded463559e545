// The mesh of a Compare call: its pieces written, as they arrive, to a file in the job's work
// directory, then read as `pcm compare --mesh` reads a file (core/io/mesh_file.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "core/base/status.h"
#include "core/io/mesh_file.h"

namespace pcm::server {

class MeshUpload {
 public:
  static constexpr uint64_t kMaxPieceBytes = uint64_t{1} << 20;  // the proto's mesh_chunk limit
  static constexpr uint64_t kMaxBytes = uint64_t{256} << 20;     // a mesh of millions of faces

  // OK for "off" and "ply"; INVALID_ARGUMENT naming the value otherwise.
  static Status CheckFormat(const std::string& format);
  // Creates <dir>/mesh.<format>. REQUIRES: CheckFormat(format) is OK. Errors of the file system
  // by errno (RESOURCE_EXHAUSTED for a full disk), naming the file.
  static Result<std::unique_ptr<MeshUpload>> Create(const std::filesystem::path& dir,
                                                    const std::string& format);
  ~MeshUpload();
  MeshUpload(const MeshUpload&) = delete;
  MeshUpload& operator=(const MeshUpload&) = delete;

  // Appends the next piece. INVALID_ARGUMENT for a piece over kMaxPieceBytes or a mesh over
  // kMaxBytes; file-system errors as Create's.
  Status Append(std::string_view piece);
  // Closes the file and reads the mesh. Its errors are the client's bytes: INVALID_ARGUMENT
  // with the reader's message, which names the file "mesh.<format>" (not the server's path).
  Result<TriangleMesh> Read();

  uint64_t pieces() const { return pieces_; }
  uint64_t bytes() const { return bytes_; }

 private:
  MeshUpload(std::filesystem::path path, int fd) : path_(std::move(path)), fd_(fd) {}
  Status Close();

  const std::filesystem::path path_;
  int fd_ = -1;
  uint64_t pieces_ = 0;
  uint64_t bytes_ = 0;
};

}  // namespace pcm::server
