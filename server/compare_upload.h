// The upload half of a Compare call as its job reads it: the header, the mesh's pieces, the
// original's chunks, the test cloud's chunks and the end marker, each checked as it comes
// (proto/pcm/v1/point_cloud.proto, CompareRequest).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "core/base/status.h"
#include "core/compare/compare.h"
#include "core/geometry/point_batch.h"
#include "core/io/mesh_file.h"
#include "pcm/v1/point_cloud.pb.h"
#include "server/mesh_upload.h"
#include "server/stream_source.h"

namespace pcm::server {

using CompareReader = MessageReader<v1::CompareRequest>;

// What a Compare call brings, with every plane each cloud's header declares.
struct CompareInput {
  PointBatch original;
  PointBatch test;
  std::optional<TriangleMesh> mesh;
};

// Not thread-safe: the job's thread reads through it.
class CompareUpload {
 public:
  // `max_points`: --max-points-per-job, both clouds together; 0 = no limit.
  CompareUpload(CompareReader& reader, uint64_t max_points)
      : reader_(reader), max_points_(max_points) {}

  // Reads the first message, which must be the header. INVALID_ARGUMENT for data before the
  // header, an unknown mode or mesh_format, a declared point count of 0; RESOURCE_EXHAUSTED for
  // declared counts over max_points (each, or both together).
  Status ReadHeader();
  // After ReadHeader: the report's options and the mesh's format ("": no mesh).
  const CompareOptions& options() const { return options_; }
  const std::string& mesh_format() const { return mesh_format_; }
  // After ReadHeader: the counts the header declared, if it did.
  std::optional<uint64_t> declared_original() const { return original_options_.declared_count; }
  std::optional<uint64_t> declared_test() const { return test_options_.declared_count; }

  // After ReadHeader: reads the rest. The mesh's pieces go to <work_dir>/mesh.<format>, which is
  // read when the first point chunk (or the end marker) comes. INVALID_ARGUMENT for a second
  // header, an empty message, mesh pieces without a mesh_format or after a point chunk (or too
  // large: MeshUpload), a mesh that cannot be read, an original chunk after a test chunk, a
  // malformed chunk, counts other than declared, a cloud without points, input that ends
  // without the end marker; RESOURCE_EXHAUSTED when both clouds pass max_points. Messages name
  // the cloud ("original: ...", "test: ...") and the chunk.
  Result<CompareInput> ReadBody(const std::filesystem::path& work_dir);

  // Points received so far (for the job's log line, after an error too).
  uint64_t original_points() const { return original_ ? original_->points() : 0; }
  uint64_t test_points() const { return test_ ? test_->points() : 0; }

 private:
  enum class Part { kMesh, kOriginal, kTest };

  Status AddMeshPiece(const std::string& piece);
  Status AddOriginal(const v1::PointChunk& chunk, CompareInput& input);
  Status AddTest(const v1::PointChunk& chunk, CompareInput& input);
  // Ends the mesh (reading it) and then the original when they are still open; `ended` says
  // what ended the original, for a count mismatch's message.
  Status EndMesh(CompareInput& input);
  Status StartTest(CompareInput& input, const char* ended);
  Status End(CompareInput& input);

  CompareReader& reader_;
  const uint64_t max_points_;
  CompareOptions options_;
  std::string mesh_format_;
  StreamSourceOptions original_options_, test_options_;
  std::optional<CloudChunks> original_, test_;
  std::unique_ptr<MeshUpload> mesh_;
  Part part_ = Part::kMesh;
  uint64_t messages_ = 0;  // read so far, the header included
};

}  // namespace pcm::server
