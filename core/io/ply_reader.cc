// PLY point source: the header is parsed at open; elements before `vertex` are skipped on the
// first Next(); elements after it are never read.
#include <algorithm>
#include <optional>
#include <utility>

#include "core/io/io_errors.h"
#include "core/io/ply_header.h"
#include "core/io/ply_records.h"
#include "core/io/ply_vertex_reader.h"
#include "core/io/readers.h"

namespace pcm::io_internal {

namespace {

class PlyPointSource final : public ChunkedSource {
 public:
  PlyPointSource(std::unique_ptr<FileReader> file, PlyHeader header, size_t vertex_index,
                 PlyVertexReader vertices, size_t chunk_points)
      : file_(std::move(file)),
        header_(std::move(header)),
        vertex_index_(vertex_index),
        vertices_(std::move(vertices)),
        chunk_points_(chunk_points) {
    info_.format = std::string("ply ") + PlyEncodingName(header_.encoding);
    info_.attributes = vertices_.attributes();
    info_.point_count = vertices_.count();
    info_.comments = header_.comments;
  }

 protected:
  Result<PointBatch> NextChunk() override;

 private:
  std::unique_ptr<FileReader> file_;
  PlyHeader header_;
  size_t vertex_index_;
  PlyVertexReader vertices_;
  size_t chunk_points_;
  bool started_ = false;
};

Result<PointBatch> PlyPointSource::NextChunk() {
  if (!started_) {
    started_ = true;
    for (size_t e = 0; e < vertex_index_; ++e) {
      PCM_RETURN_IF_ERROR(SkipPlyElement(*file_, header_, header_.elements[e]));
    }
  }
  if (vertices_.done()) return PointBatch(info_.attributes);
  PCM_ASSIGN_OR_RETURN(PointBatch chunk, vertices_.ReadChunk(*file_, chunk_points_));
  info_.origin = vertices_.origin();
  if (vertices_.done() && vertex_index_ + 1 == header_.elements.size()) {
    PCM_RETURN_IF_ERROR(CheckNothingFollows(*file_, header_,
                                            "the " + std::to_string(vertices_.count()) +
                                                " declared points (more points than declared?)"));
  }
  return chunk;
}

}  // namespace

Result<std::unique_ptr<PointSource>> OpenPlySource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options) {
  PCM_ASSIGN_OR_RETURN(PlyHeader header, ReadPlyHeader(*file));
  std::optional<size_t> vertex_index = header.Find("vertex");
  if (!vertex_index.has_value()) {
    return LineError(file->path(), header.end_line, "no 'vertex' element in the header");
  }
  const PlyElement& element = header.elements[*vertex_index];
  if (element.count == 0) {
    return LineError(file->path(), element.header_line,
                     "zero points: element 'vertex' declares 0 (a point cloud needs at least one)");
  }
  PCM_ASSIGN_OR_RETURN(
      PlyVertexReader vertices,
      PlyVertexReader::Create(file->path(), header, *vertex_index, options.read_normals));
  // Elements after `vertex` are never read.
  PCM_RETURN_IF_ERROR(CheckPlyBodySize(*file, header, *vertex_index + 1));
  size_t chunk_points = std::max<size_t>(options.chunk_points, 1);
  return std::unique_ptr<PointSource>(std::make_unique<PlyPointSource>(
      std::move(file), std::move(header), *vertex_index, std::move(vertices), chunk_points));
}

}  // namespace pcm::io_internal
