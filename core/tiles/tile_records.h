// The tiled engine's on-disk point record, shared by the spill (core/tiles/tile_set.cc) and the
// tile files (core/tiles/tile_files.cc): x y z float32, then nx ny nz float32 when the attributes
// have normals, then a feature byte when they have features; little-endian as in memory, no
// padding. Private to core/tiles.
#pragma once

#include <cassert>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm::tiles_internal {

// Bytes of one record with `attributes`.
inline size_t RecordBytes(const Attributes& attributes) {
  return sizeof(Vec3f) + (attributes.normals ? sizeof(Vec3f) : 0) +
         (attributes.features ? sizeof(Feature) : 0);
}

// Writes point i of `points` as a record with `attributes` at `out` (RecordBytes(attributes)
// bytes). REQUIRES: points carries `attributes`.
inline void EncodeRecord(const PointBatch& points, size_t i, const Attributes& attributes,
                         uint8_t* out) {
  std::memcpy(out, points.positions()[i].data(), sizeof(Vec3f));
  out += sizeof(Vec3f);
  if (attributes.normals) {
    std::memcpy(out, points.normals()[i].data(), sizeof(Vec3f));
    out += sizeof(Vec3f);
  }
  if (attributes.features) *out = static_cast<uint8_t>(points.features()[i]);
}

// Appends the records of points [begin, end) of `points` to `out`.
inline void EncodeRecords(const PointBatch& points, size_t begin, size_t end,
                          const Attributes& attributes, std::vector<uint8_t>& out) {
  const size_t record = RecordBytes(attributes);
  const size_t at = out.size();
  out.resize(at + (end - begin) * record);
  uint8_t* dst = out.data() + at;
  for (size_t i = begin; i < end; ++i, dst += record) EncodeRecord(points, i, attributes, dst);
}

// Replaces the contents of `points` (which has `attributes`) with the records in `bytes`.
// REQUIRES: bytes.size() is a multiple of RecordBytes(attributes).
inline void DecodeRecords(std::span<const uint8_t> bytes, const Attributes& attributes,
                          PointBatch& points) {
  assert(points.attributes() == attributes);
  const size_t record = RecordBytes(attributes);
  assert(bytes.size() % record == 0);
  const size_t n = bytes.size() / record;
  points.Clear();
  points.Resize(n);
  const uint8_t* in = bytes.data();
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(points.positions()[i].data(), in, sizeof(Vec3f));
    in += sizeof(Vec3f);
    if (attributes.normals) {
      std::memcpy(points.normals()[i].data(), in, sizeof(Vec3f));
      in += sizeof(Vec3f);
    }
    if (attributes.features) points.features()[i] = static_cast<Feature>(*in++);
  }
}

}  // namespace pcm::tiles_internal
