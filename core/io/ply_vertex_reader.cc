#include "core/io/ply_vertex_reader.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "core/io/io_errors.h"
#include "core/io/origin.h"
#include "core/io/ply_records.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

namespace {

constexpr const char* kFieldNames[] = {"x", "y", "z", "nx", "ny", "nz", "feature"};

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

}  // namespace

std::string CoordinateProblem(uint64_t point, int axis, double read, double origin) {
  if (std::isfinite(NarrowToFloat(read - origin))) return "";
  const std::string where = "point index " + std::to_string(point) + ": ";
  const std::string value = std::string(kFieldNames[axis]) + " = " + FormatNumber(read);
  if (!std::isfinite(read)) {
    return where + "non-finite coordinate " + value +
           " (coordinates must be finite, not NaN or infinite)";
  }
  const std::string limit = FormatNumber(FLT_MAX);
  if (origin == 0) {
    return where + "coordinate out of range: " + value + " is beyond a float's range (±" + limit +
           "), in which pcm holds positions";
  }
  return where + "coordinate out of range: " + value + " lies " + FormatNumber(read - origin) +
         " from the cloud's origin (" + kFieldNames[axis] + " = " + FormatNumber(origin) +
         ", its first point rounded), beyond the ±" + limit +
         " a float offset from it can hold, in which pcm holds positions";
}

std::string FeatureProblem(uint64_t point, double value) {
  if (IsFeatureValue(value)) return "";
  return "point index " + std::to_string(point) + ": invalid feature value " + FormatNumber(value) +
         " (allowed: 0 flat, 1 crease, 2 corner)";
}

Result<PlyVertexReader::FieldProperties> PlyVertexReader::FindFields(const std::string& path,
                                                                     const PlyElement& element,
                                                                     bool read_normals) {
  auto line_error = [&](const std::string& message) {
    return LineError(path, element.header_line, message);
  };
  FieldProperties found;
  for (int f = 0; f < kFieldCount; ++f) {
    found[f] = element.Find(kFieldNames[f]);
    if (found[f].has_value() && element.properties[*found[f]].is_list()) {
      return line_error("property " + Quote(kFieldNames[f]) + " of element " + Quote(element.name) +
                        " is a list; it must be a scalar");
    }
  }
  for (int axis = kX; axis <= kZ; ++axis) {
    if (!found[axis].has_value()) {
      return line_error("element " + Quote(element.name) + " has no " + Quote(kFieldNames[axis]) +
                        " property (x, y and z are required)");
    }
  }
  bool normals = read_normals && found[kNx] && found[kNy] && found[kNz];
  if (!normals) found[kNx] = found[kNy] = found[kNz] = std::nullopt;
  return found;
}

Result<PlyVertexReader> PlyVertexReader::Create(const std::string& path, const PlyHeader& header,
                                                size_t element_index, bool read_normals) {
  PlyVertexReader reader;
  reader.path_ = path;
  reader.element_ = header.elements[element_index];
  reader.encoding_ = header.encoding;
  reader.swap_ = header.NeedsSwap();
  const PlyElement& element = reader.element_;
  PCM_ASSIGN_OR_RETURN(FieldProperties found, FindFields(path, element, read_normals));
  reader.attributes_ =
      Attributes{.normals = found[kNx].has_value(), .features = found[kFeature].has_value()};
  reader.property_field_.assign(element.properties.size(), -1);
  for (int f = 0; f < kFieldCount; ++f) {
    if (!found[f].has_value()) continue;
    reader.property_field_[*found[f]] = f;
    reader.slots_[f].type = element.properties[*found[f]].type;
  }
  if (header.encoding != PlyEncoding::kAscii) reader.record_size_ = element.FixedRecordSize();
  if (reader.record_size_.has_value()) {
    size_t offset = 0;
    for (size_t p = 0; p < element.properties.size(); ++p) {
      if (reader.property_field_[p] >= 0) reader.slots_[reader.property_field_[p]].offset = offset;
      offset += PlyScalarSize(element.properties[p].type);
    }
  }
  return reader;
}

Result<PointBatch> PlyVertexReader::ReadChunk(FileReader& file, size_t max_points) {
  uint64_t n64 = std::min<uint64_t>(max_points, element_.count - points_read_);
  // A header may declare more points than the file holds; allocate only what could be there
  // (plus one record, so the decoder reports the truncation).
  uint64_t min_record = record_size_.value_or(1);
  n64 = std::min(n64, file.RemainingBound() / min_record + 1);
  size_t n = static_cast<size_t>(n64);
  PointBatch batch(attributes_);
  batch.Resize(n);
  Status status;
  if (encoding_ == PlyEncoding::kAscii) {
    status = DecodeAscii(file, batch);
  } else if (record_size_.has_value()) {
    status = DecodeFixed(file, batch);
  } else {
    status = DecodeVariable(file, batch);
  }
  PCM_RETURN_IF_ERROR(status);
  points_read_ += n;
  return batch;
}

void PlyVertexReader::FixOrigin(const Vec3d& first) {
  origin_ = OriginFor(first);
  origin_fixed_ = true;
}

Status PlyVertexReader::TruncatedError(const FileReader& file, size_t points_in_chunk) const {
  return TruncatedAt(file, "the file ends after " + std::to_string(points_read_ + points_in_chunk) +
                               " of " + std::to_string(element_.count) + " declared points");
}

Status PlyVertexReader::DecodeFixed(FileReader& file, PointBatch& batch) {
  const size_t record_size = *record_size_;
  size_t done = 0;
  while (done < batch.size()) {
    PCM_RETURN_IF_ERROR(file.Fill(record_size));
    if (file.available() < record_size) return TruncatedError(file, done);
    size_t n = std::min(batch.size() - done, file.available() / record_size);
    if (!origin_fixed_) {
      Vec3d first;
      for (int axis = kX; axis <= kZ; ++axis) {
        first[axis] = LoadScalar(file.data() + slots_[axis].offset, slots_[axis].type, swap_);
      }
      FixOrigin(first);
    }
    PCM_RETURN_IF_ERROR(swap_ ? DecodeBlock<true>(file.data(), file.offset(), done, n, batch)
                              : DecodeBlock<false>(file.data(), file.offset(), done, n, batch));
    file.Consume(n * record_size);
    done += n;
  }
  return Status::Ok();
}

namespace {

// Decodes three consecutive fields (x y z or nx ny nz) of n fixed-size records into out.
template <bool kSwap, typename Slot>
void DecodeTriples(const uint8_t* records, size_t record_size, size_t n, const Slot* slots,
                   Vec3f* out, const Vec3d& origin = Vec3d::Zero()) {
  if (origin != Vec3d::Zero()) {  // offsets from the origin, computed in double
    const uint8_t* p = records;
    for (size_t i = 0; i < n; ++i, p += record_size) {
      for (int axis = 0; axis < 3; ++axis) {
        out[i][axis] = NarrowToFloat(LoadAsDouble<kSwap>(p + slots[axis].offset, slots[axis].type) -
                                     origin[axis]);
      }
    }
    return;
  }
  bool packed_floats =
      !kSwap && slots[0].type == PlyScalar::kFloat32 && slots[1].type == PlyScalar::kFloat32 &&
      slots[2].type == PlyScalar::kFloat32 && slots[1].offset == slots[0].offset + 4 &&
      slots[2].offset == slots[0].offset + 8;
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  if (packed_floats && record_size == sizeof(Vec3f)) {
    std::memcpy(static_cast<void*>(out), records, n * sizeof(Vec3f));
  } else if (packed_floats) {
    const uint8_t* p = records + slots[0].offset;
    for (size_t i = 0; i < n; ++i, p += record_size) std::memcpy(out[i].data(), p, sizeof(Vec3f));
  } else {
    const uint8_t* p = records;
    for (size_t i = 0; i < n; ++i, p += record_size) {
      out[i] = Vec3f(LoadAsFloat<kSwap>(p + slots[0].offset, slots[0].type),
                     LoadAsFloat<kSwap>(p + slots[1].offset, slots[1].type),
                     LoadAsFloat<kSwap>(p + slots[2].offset, slots[2].type));
    }
  }
}

}  // namespace

template <bool kSwap>
Status PlyVertexReader::DecodeBlock(const uint8_t* records, uint64_t base_offset, size_t first,
                                    size_t n, PointBatch& batch) const {
  const size_t record_size = *record_size_;
  Vec3f* positions = batch.positions().data() + first;
  DecodeTriples<kSwap>(records, record_size, n, &slots_[kX], positions, origin_);
  for (size_t i = 0; i < n; ++i) {
    if (positions[i].allFinite()) [[likely]]
      continue;
    int axis = std::isfinite(positions[i].x()) ? (std::isfinite(positions[i].y()) ? kZ : kY) : kX;
    const uint8_t* value = records + i * record_size + slots_[axis].offset;
    return ByteError(
        path_, base_offset + i * record_size + slots_[axis].offset,
        CoordinateProblem(points_read_ + first + i, axis,
                          LoadAsDouble<kSwap>(value, slots_[axis].type), origin_[axis]));
  }
  if (attributes_.normals) {
    DecodeTriples<kSwap>(records, record_size, n, &slots_[kNx], batch.normals().data() + first);
  }
  if (attributes_.features) {
    const Slot& slot = slots_[kFeature];
    Feature* features = batch.features().data() + first;
    for (size_t i = 0; i < n; ++i) {
      double value = LoadAsDouble<kSwap>(records + i * record_size + slot.offset, slot.type);
      if (!IsFeatureValue(value)) [[unlikely]] {
        return ByteError(path_, base_offset + i * record_size + slot.offset,
                         FeatureProblem(points_read_ + first + i, value));
      }
      features[i] = static_cast<Feature>(static_cast<uint8_t>(value));
    }
  }
  return Status::Ok();
}

template <typename Where>
Status PlyVertexReader::Store(const FieldValues& values, size_t i, PointBatch& batch,
                              const Where& where) const {
  uint64_t point = points_read_ + i;
  Vec3f& position = batch.positions()[i];
  for (int axis = kX; axis <= kZ; ++axis) {
    position[axis] = NarrowToFloat(values[axis] - origin_[axis]);
    if (!std::isfinite(position[axis])) {
      return where(axis, CoordinateProblem(point, axis, values[axis], origin_[axis]));
    }
  }
  if (attributes_.normals) {
    batch.normals()[i] =
        Vec3f(NarrowToFloat(values[kNx]), NarrowToFloat(values[kNy]), NarrowToFloat(values[kNz]));
  }
  if (attributes_.features) {
    if (!IsFeatureValue(values[kFeature])) {
      return where(kFeature, FeatureProblem(point, values[kFeature]));
    }
    batch.features()[i] = static_cast<Feature>(static_cast<uint8_t>(values[kFeature]));
  }
  return Status::Ok();
}

Status PlyVertexReader::DecodeVariable(FileReader& file, PointBatch& batch) {
  for (size_t i = 0; i < batch.size(); ++i) {
    FieldValues values{};
    std::array<uint64_t, kFieldCount> offsets{};
    for (size_t p = 0; p < element_.properties.size(); ++p) {
      const PlyProperty& property = element_.properties[p];
      if (property.is_list()) {
        PCM_ASSIGN_OR_RETURN(std::optional<uint64_t> count,
                             ReadBinaryListCount(file, *property.list_count, swap_, property.name));
        if (!count.has_value()) return TruncatedError(file, i);
        PCM_ASSIGN_OR_RETURN(bool complete, SkipBinaryListItems(file, property.type, *count));
        if (!complete) return TruncatedError(file, i);
        continue;
      }
      size_t size = PlyScalarSize(property.type);
      PCM_RETURN_IF_ERROR(file.Fill(size));
      if (file.available() < size) return TruncatedError(file, i);
      if (int f = property_field_[p]; f >= 0) {
        values[f] = LoadScalar(file.data(), property.type, swap_);
        offsets[f] = file.offset();
      }
      file.Consume(size);
    }
    if (!origin_fixed_) FixOrigin(Vec3d(values[kX], values[kY], values[kZ]));
    PCM_RETURN_IF_ERROR(Store(values, i, batch, [&](int f, const std::string& message) {
      return ByteError(path_, offsets[f], message);
    }));
  }
  return Status::Ok();
}

Result<PlyVertexReader::FieldValues> PlyVertexReader::ParseAsciiRecord(const FileReader& file,
                                                                       std::string_view line,
                                                                       uint64_t point) const {
  auto error = [&](const std::string& message) {
    return LineError(path_, file.line_number(), message);
  };
  FieldScanner fields(line, /*commas_separate=*/false);
  FieldValues values{};
  for (size_t p = 0; p < element_.properties.size(); ++p) {
    const PlyProperty& property = element_.properties[p];
    std::string_view field = fields.Next();
    auto context = [&] {
      return " for property " + Quote(property.name) + " of point index " + std::to_string(point);
    };
    if (field.empty()) return error("too few values: no value" + context());
    if (property.is_list()) {
      std::optional<int64_t> count = ParseInt(field);
      if (!count.has_value() || *count < 0) {
        return error("invalid list count " + Quote(field) + context());
      }
      for (int64_t c = 0; c < *count; ++c) {
        if (fields.Next().empty()) return error("too few values: list ends early" + context());
      }
      continue;
    }
    int f = property_field_[p];
    if (f < 0) continue;
    // Values of float properties are parsed to float directly (one rounding, not two); double
    // ones in double, so that offsets from a large origin keep their digits.
    std::optional<double> value;
    if (f == kFeature || property.type == PlyScalar::kFloat64) {
      value = ParseDouble(field);
    } else if (std::optional<float> narrow = ParseFloat(field)) {
      value = *narrow;
      if (std::optional<double> wide;
          !std::isfinite(*narrow) && (wide = ParseDouble(field)) && std::isfinite(*wide)) {
        return error("value out of range: " + Quote(field) + context() +
                     " is beyond a float's range (±" + FormatNumber(FLT_MAX) + ")");
      }
    }
    if (!value.has_value()) return error("non-numeric value " + Quote(field) + context());
    values[f] = *value;
  }
  if (std::string_view extra = fields.Next(); !extra.empty()) {
    return error("extra value " + Quote(extra) + " after the " +
                 std::to_string(element_.properties.size()) + " properties of point index " +
                 std::to_string(point));
  }
  return values;
}

Status PlyVertexReader::DecodeAscii(FileReader& file, PointBatch& batch) {
  for (size_t i = 0; i < batch.size(); ++i) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(file, false));
    auto error = [&](const std::string& message) {
      return LineError(path_, file.line_number(), message);
    };
    if (!line.has_value()) {
      return error("truncated: the file ends after " + std::to_string(points_read_ + i) + " of " +
                   std::to_string(element_.count) + " declared points");
    }
    PCM_ASSIGN_OR_RETURN(FieldValues values, ParseAsciiRecord(file, *line, points_read_ + i));
    if (!origin_fixed_) FixOrigin(Vec3d(values[kX], values[kY], values[kZ]));
    PCM_RETURN_IF_ERROR(
        Store(values, i, batch, [&](int, const std::string& message) { return error(message); }));
  }
  return Status::Ok();
}

}  // namespace pcm::io_internal
