// Private to core/io: decodes the records of a PLY `vertex` element (ascii or binary, fixed or
// list-bearing records) into point batches, validating coordinates and feature tags.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/io/file_reader.h"
#include "core/io/ply_header.h"

namespace pcm::io_internal {

class PlyVertexReader {
 public:
  // Plans decoding of header.elements[element_index]. Errors (header line): no x, y or z, or a
  // list where a scalar is needed. Normals are read when read_normals and nx ny nz all exist;
  // feature tags whenever a `feature` property exists.
  static Result<PlyVertexReader> Create(const std::string& path, const PlyHeader& header,
                                        size_t element_index, bool read_normals);

  Attributes attributes() const { return attributes_; }
  uint64_t count() const { return element_.count; }
  bool done() const { return points_read_ == element_.count; }
  // The origin positions are offsets from (core/io/origin.h), fixed by the first point read.
  const Vec3d& origin() const { return origin_; }

  // Decodes the next min(max_points, remaining) points from `file`, positioned at the next
  // vertex record. Errors name the byte offset or line, and the point index.
  Result<PointBatch> ReadChunk(FileReader& file, size_t max_points);

 private:
  enum Field : int { kX, kY, kZ, kNx, kNy, kNz, kFeature, kFieldCount };
  struct Slot {
    size_t offset = 0;  // in a fixed-size binary record
    PlyScalar type = PlyScalar::kFloat32;
  };
  // Per Field: the index of the property that feeds it, if read.
  using FieldProperties = std::array<std::optional<size_t>, kFieldCount>;
  // Per Field: the value of one record (x y z nx ny nz feature).
  using FieldValues = std::array<double, kFieldCount>;

  PlyVertexReader() = default;
  static Result<FieldProperties> FindFields(const std::string& path, const PlyElement& element,
                                            bool read_normals);
  Status DecodeFixed(FileReader& file, PointBatch& batch);
  template <bool kSwap>
  Status DecodeBlock(const uint8_t* records, uint64_t base_offset, size_t first, size_t n,
                     PointBatch& batch) const;
  Status DecodeVariable(FileReader& file, PointBatch& batch);
  // Fixes origin_ from the first point's coordinates, once.
  void FixOrigin(const Vec3d& first);
  Status DecodeAscii(FileReader& file, PointBatch& batch);
  Result<FieldValues> ParseAsciiRecord(const FileReader& file, std::string_view line,
                                       uint64_t point) const;
  // Stores values (x y z nx ny nz feature) as point `i` of batch, after checking them;
  // `where` formats the location of field f for an error message.
  template <typename Where>
  Status Store(const FieldValues& values, size_t i, PointBatch& batch, const Where& where) const;
  Status TruncatedError(const FileReader& file, size_t points_in_chunk) const;

  std::string path_;
  PlyElement element_;
  PlyEncoding encoding_ = PlyEncoding::kAscii;
  bool swap_ = false;
  Attributes attributes_;
  std::array<Slot, kFieldCount> slots_{};
  std::vector<int> property_field_;    // per property: the Field it feeds, or -1
  std::optional<size_t> record_size_;  // binary records without lists
  uint64_t points_read_ = 0;
  Vec3d origin_ = Vec3d::Zero();
  bool origin_fixed_ = false;
};

// What is wrong with coordinate `axis` (0 x, 1 y, 2 z) of point `point`, `read` as the file
// holds it, when its float offset from the cloud's origin `origin` (that axis of
// CloudInfo::origin) is not finite: "point index 12: non-finite coordinate x = nan ..." when the
// file's value is NaN or infinite, else "point index 12: coordinate out of range: x = 3.4e+38
// ..." (finite, but beyond a float's ±3.4e38 once the origin is taken off). "" when the offset
// is finite.
std::string CoordinateProblem(uint64_t point, int axis, double read, double origin = 0);
inline bool IsFeatureValue(double value) { return value == 0 || value == 1 || value == 2; }
// "point index 12: invalid feature value 3 ...", or "" when the value is 0, 1 or 2.
std::string FeatureProblem(uint64_t point, double value);

}  // namespace pcm::io_internal
