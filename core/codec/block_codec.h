// One .pcmz block's payload: its points quantised on the grid, sorted by Morton code, then
// positions, tags and normals coded (docs/pcmz-format.md, "Block payload"). A block decodes on
// its own, from the header's fields alone.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/codec/normal_coder.h"
#include "core/geometry/point_batch.h"

namespace pcm::codec {

// What every block of a stream shares (the header's fields).
struct BlockFormat {
  double step = 0;       // the grid step, in the cloud's units (> 0)
  Attributes planes;     // normals, features: the planes each block carries
  NormalCoding normals;  // their tolerance and explicit bits, when planes.normals
};

// The grid cell of a coordinate: round(value / step). Values out of ±2^52 steps are refused by
// the encoder before they get here.
inline int64_t GridCell(float value, double step) {
  return static_cast<int64_t>(std::llround(static_cast<double>(value) / step));
}
// The coordinate of a grid cell, as the decoder gives it.
inline float GridValue(int64_t cell, double step) {
  return static_cast<float>(static_cast<double>(cell) * step);
}

// Encodes `points` (with at least format.planes' attributes; finite positions whose cells span
// less than 2^kMaxDepth a side and lie within ±2^52 cells). Returns the payload; `decoded`, when
// given, receives the points exactly as DecodeBlock will give them back.
Result<std::vector<uint8_t>> EncodeBlock(const PointBatch& points, const BlockFormat& format,
                                         PointBatch* decoded = nullptr);

// Decodes a payload of `point_count` points. INVALID_ARGUMENT, saying what is wrong, for bytes
// that do not decode to exactly that many points; memory is bounded by point_count.
Result<PointBatch> DecodeBlock(std::span<const uint8_t> payload, uint32_t point_count,
                               const BlockFormat& format);

}  // namespace pcm::codec
