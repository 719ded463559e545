// XYZ and OFF point sources. Both read text lines through FileReader, parsing numbers in place.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>

#include "core/io/io_errors.h"
#include "core/io/off_format.h"
#include "core/io/origin.h"
#include "core/io/ply_records.h"
#include "core/io/ply_vertex_reader.h"
#include "core/io/readers.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

namespace {

// XYZ: "x y z" or "x y z nx ny nz" per line, whitespace or comma separated; blank lines and
// '#' lines skipped. The column count is fixed by the first data line.
class XyzSource final : public ChunkedSource {
 public:
  XyzSource(std::unique_ptr<FileReader> file, size_t chunk_points)
      : file_(std::move(file)), chunk_points_(chunk_points) {}

  // Reads up to the first data line, which fixes the column count.
  Status Start(bool read_normals);

 private:
  Result<PointBatch> NextChunk() override;
  // Parses the line last read into values_.
  Status ParseLine(std::string_view line);

  std::unique_ptr<FileReader> file_;
  size_t chunk_points_;
  size_t columns_ = 0;
  uint64_t first_line_ = 0;
  uint64_t points_read_ = 0;
  bool pending_ = false;  // values_ holds the first line, not yet delivered
  bool at_end_ = false;
  std::array<double, 6> values_{};  // x y z as read; offsets from info_.origin are stored
};

Status XyzSource::Start(bool read_normals) {
  PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(*file_, true));
  if (!line.has_value()) {
    return FileError(file_->path(), "zero points: the file has no data lines");
  }
  first_line_ = file_->line_number();
  FloatFields fields = ParseFloatFields(*line, true, values_);
  if (fields.count != 3 && fields.count != 6) {
    return LineError(file_->path(), first_line_,
                     "the first data line has " + std::to_string(fields.count) +
                         " values; expected 3 (x y z) or 6 (x y z nx ny nz)");
  }
  columns_ = fields.count;
  // The origin first: ParseLine checks offsets from it.
  info_.origin = OriginFor(Vec3d(values_[0], values_[1], values_[2]));
  PCM_RETURN_IF_ERROR(ParseLine(*line));
  pending_ = true;
  info_.format = "xyz";
  info_.attributes.normals = columns_ == 6 && read_normals;
  return Status::Ok();
}

Status XyzSource::ParseLine(std::string_view line) {
  auto error = [&](const std::string& message) {
    return LineError(file_->path(), file_->line_number(), message);
  };
  FloatFields fields = ParseFloatFields(line, true, std::span(values_).first(columns_));
  if (!fields.bad.empty()) {
    return error("non-numeric value " + Quote(fields.bad) + " in column " +
                 std::to_string(fields.bad_column) + " (expected numbers)");
  }
  if (fields.count != columns_) {
    return error("line has " + std::to_string(fields.count) + " values, expected " +
                 std::to_string(columns_) +
                 " (the column count is fixed by the first data line, line " +
                 std::to_string(first_line_) + ")");
  }
  for (int axis = 0; axis < 3; ++axis) {
    const float offset = NarrowToFloat(values_[axis] - info_.origin[axis]);
    if (!std::isfinite(offset)) {
      return error(CoordinateProblem(points_read_, axis, values_[axis], info_.origin[axis]));
    }
  }
  return Status::Ok();
}

Result<PointBatch> XyzSource::NextChunk() {
  PointBatch batch(info_.attributes);
  if (at_end_) return batch;
  batch.Reserve(file_->ReserveBound(chunk_points_, 6));
  while (batch.size() < chunk_points_) {
    if (!pending_) {
      PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(*file_, true));
      if (!line.has_value()) {
        at_end_ = true;
        break;
      }
      PCM_RETURN_IF_ERROR(ParseLine(*line));
    }
    pending_ = false;
    const Vec3f position = (Vec3d(values_[0], values_[1], values_[2]) - info_.origin).cast<float>();
    if (info_.attributes.normals) {
      batch.Append(position, Vec3f(NarrowToFloat(values_[3]), NarrowToFloat(values_[4]),
                                   NarrowToFloat(values_[5])));
    } else {
      batch.Append(position);
    }
    ++points_read_;
  }
  return batch;
}

// OFF: the vertices are the points; faces are not read.
class OffSource final : public ChunkedSource {
 public:
  OffSource(std::unique_ptr<FileReader> file, OffHeader header, bool read_normals,
            size_t chunk_points)
      : file_(std::move(file)), header_(header), chunk_points_(chunk_points) {
    info_.format = "off";
    info_.attributes.normals = header_.normals && read_normals;
    info_.point_count = header_.vertex_count;
  }

 private:
  Result<PointBatch> NextChunk() override;

  std::unique_ptr<FileReader> file_;
  OffHeader header_;
  size_t chunk_points_;
  uint64_t points_read_ = 0;
};

Result<PointBatch> OffSource::NextChunk() {
  PointBatch batch(info_.attributes);
  size_t n =
      static_cast<size_t>(std::min<uint64_t>(chunk_points_, header_.vertex_count - points_read_));
  batch.Reserve(file_->ReserveBound(n, 6));
  for (size_t i = 0; i < n; ++i) {
    PCM_ASSIGN_OR_RETURN(OffVertex vertex, ReadOffVertex(*file_, header_, points_read_));
    if (info_.attributes.normals) {
      batch.Append(vertex.position, vertex.normal);
    } else {
      batch.Append(vertex.position);
    }
    ++points_read_;
  }
  if (n > 0 && points_read_ == header_.vertex_count && header_.face_count == 0) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextOffLine(*file_));
    if (line.has_value()) {
      return LineError(file_->path(), file_->line_number(),
                       "trailing data after the " + std::to_string(header_.vertex_count) +
                           " declared points (more points than declared?): " + Quote(*line));
    }
  }
  return batch;
}

}  // namespace

Result<std::unique_ptr<PointSource>> OpenXyzSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options) {
  auto source =
      std::make_unique<XyzSource>(std::move(file), std::max<size_t>(options.chunk_points, 1));
  PCM_RETURN_IF_ERROR(source->Start(options.read_normals));
  return std::unique_ptr<PointSource>(std::move(source));
}

Result<std::unique_ptr<PointSource>> OpenOffSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options) {
  PCM_ASSIGN_OR_RETURN(OffHeader header, ReadOffHeader(*file));
  if (header.vertex_count == 0) {
    return LineError(file->path(), file->line_number(),
                     "zero points: the counts line declares 0 vertices (a point cloud needs at "
                     "least one)");
  }
  PCM_RETURN_IF_ERROR(CheckOffBodySize(*file, header, /*with_faces=*/false));
  return std::unique_ptr<PointSource>(std::make_unique<OffSource>(
      std::move(file), header, options.read_normals, std::max<size_t>(options.chunk_points, 1)));
}

}  // namespace pcm::io_internal
