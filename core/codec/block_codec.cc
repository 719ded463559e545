#include "core/codec/block_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

#include "core/codec/geometry_coder.h"
#include "core/codec/morton.h"
#include "core/codec/range_coder.h"

namespace pcm::codec {

namespace {

void PutVarint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

uint64_t ZigZag64(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
int64_t UnZigZag64(uint64_t v) {
  return static_cast<int64_t>(v >> 1) ^ -static_cast<int64_t>(v & 1);
}

// Reads a LEB128 number of at most 10 bytes from bytes[*at...], advancing *at.
Result<uint64_t> GetVarint(std::span<const uint8_t> bytes, size_t* at, const char* field) {
  uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (*at >= bytes.size()) {
      return InvalidArgumentError(std::string("block payload: ends inside its ") + field);
    }
    const uint8_t byte = bytes[(*at)++];
    v |= uint64_t{byte & 0x7Fu} << shift;
    if ((byte & 0x80) == 0) return v;
  }
  return InvalidArgumentError(std::string("block payload: its ") + field + " runs over 10 bytes");
}

// Tags in the block's order, each under the previous one's.
struct TagModels {
  BitModel is_flat[kFeatureCount];
  BitModel is_corner[kFeatureCount];
};

void EncodeTags(std::span<const Feature> tags, RangeEncoder& coder) {
  TagModels models;
  int previous = 0;
  for (Feature tag : tags) {
    const int t = static_cast<int>(tag);
    coder.Encode(models.is_flat[previous], t != 0);
    if (t != 0) coder.Encode(models.is_corner[previous], t == 2);
    previous = t;
  }
}

std::vector<Feature> DecodeTags(size_t count, RangeDecoder& coder) {
  TagModels models;
  std::vector<Feature> tags(count);
  int previous = 0;
  for (Feature& tag : tags) {
    int t = 0;
    if (coder.Decode(models.is_flat[previous]))
      t = coder.Decode(models.is_corner[previous]) ? 2 : 1;
    tag = static_cast<Feature>(t);
    previous = t;
  }
  return tags;
}

constexpr int64_t kCellLimit = int64_t{1} << 52;

}  // namespace

Result<std::vector<uint8_t>> EncodeBlock(const PointBatch& points, const BlockFormat& format,
                                         PointBatch* decoded) {
  const size_t n = points.size();
  if (n == 0) return InvalidArgumentError("block: no points");
  std::vector<int64_t> cells(3 * n);
  int64_t lo[3] = {kCellLimit, kCellLimit, kCellLimit},
          hi[3] = {-kCellLimit, -kCellLimit, -kCellLimit};
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const float value = points.positions()[i][a];
      const double steps = static_cast<double>(value) / format.step;
      if (!std::isfinite(steps) || std::abs(steps) >= double(kCellLimit)) {
        return InvalidArgumentError(
            "block: point " + std::to_string(i) + " lies " + std::to_string(value) +
            " from the origin, beyond 2^52 steps of " + std::to_string(format.step));
      }
      cells[3 * i + a] = GridCell(value, format.step);
      lo[a] = std::min(lo[a], cells[3 * i + a]);
      hi[a] = std::max(hi[a], cells[3 * i + a]);
    }
  }
  uint64_t extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, static_cast<uint64_t>(hi[a] - lo[a]));
  const int depth = std::bit_width(extent);
  if (depth > kMaxDepth) {
    return InvalidArgumentError("block: its points span " + std::to_string(extent) +
                                " grid steps, more than 2^21");
  }
  std::vector<std::pair<uint64_t, uint32_t>> order(n);
  for (size_t i = 0; i < n; ++i) {
    const int64_t* c = &cells[3 * i];
    order[i] = {MortonCode(uint32_t(c[0] - lo[0]), uint32_t(c[1] - lo[1]), uint32_t(c[2] - lo[2])),
                static_cast<uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  std::vector<uint64_t> codes(n);
  for (size_t i = 0; i < n; ++i) codes[i] = order[i].first;

  RangeEncoder coder;
  EncodeGeometry(codes, depth, coder);
  PointBatch out(format.planes);
  out.Resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int64_t* c = &cells[3 * order[i].second];
    out.positions()[i] = Vec3f(GridValue(c[0], format.step), GridValue(c[1], format.step),
                               GridValue(c[2], format.step));
  }
  if (format.planes.features) {
    for (size_t i = 0; i < n; ++i) out.features()[i] = points.features()[order[i].second];
    EncodeTags(out.features(), coder);
  }
  if (format.planes.normals) {
    std::vector<Vec3f> normals(n);
    std::vector<GridPoint> local(n);
    for (size_t i = 0; i < n; ++i) {
      normals[i] = points.normals()[order[i].second];
      for (int a = 0; a < 3; ++a) local[i][a] = cells[3 * order[i].second + a] - lo[a];
    }
    std::vector<Vec3f> coded = EncodeNormals(local, out.features(), normals, format.normals, coder);
    std::copy(coded.begin(), coded.end(), out.normals().begin());
  }
  std::vector<uint8_t> payload;
  for (int a = 0; a < 3; ++a) PutVarint(payload, ZigZag64(lo[a]));
  payload.push_back(static_cast<uint8_t>(depth));
  const std::vector<uint8_t> body = coder.Finish();
  payload.insert(payload.end(), body.begin(), body.end());
  if (decoded != nullptr) *decoded = std::move(out);
  return payload;
}

Result<PointBatch> DecodeBlock(std::span<const uint8_t> payload, uint32_t point_count,
                               const BlockFormat& format) {
  if (point_count == 0) return InvalidArgumentError("block payload: a block of 0 points");
  size_t at = 0;
  int64_t anchor[3];
  static const char* kAnchorFields[3] = {"anchor x", "anchor y", "anchor z"};
  for (int a = 0; a < 3; ++a) {
    PCM_ASSIGN_OR_RETURN(uint64_t zigzag, GetVarint(payload, &at, kAnchorFields[a]));
    anchor[a] = UnZigZag64(zigzag);
    if (anchor[a] <= -kCellLimit || anchor[a] >= kCellLimit) {
      return InvalidArgumentError(std::string("block payload: its ") + kAnchorFields[a] +
                                  " lies beyond 2^52 grid steps");
    }
  }
  if (at >= payload.size()) return InvalidArgumentError("block payload: ends before its depth");
  const int depth = payload[at++];
  if (depth > kMaxDepth) {
    return InvalidArgumentError("block payload: depth " + std::to_string(depth) +
                                " is more than the 21 allowed");
  }
  RangeDecoder coder(payload.subspan(at));
  PCM_ASSIGN_OR_RETURN(std::vector<uint64_t> codes, DecodeGeometry(coder, depth, point_count));
  PointBatch out(format.planes);
  out.Resize(point_count);
  static const char kAxes[] = "xyz";
  for (size_t i = 0; i < point_count; ++i) {
    const uint64_t code = codes[i];
    const int64_t cell[3] = {anchor[0] + MortonX(code), anchor[1] + MortonY(code),
                             anchor[2] + MortonZ(code)};
    for (int a = 0; a < 3; ++a) {
      const float value = GridValue(cell[a], format.step);
      // A step the header allows can still put a cell past a float's range (±3.4e38).
      if (!std::isfinite(value)) {
        char step[32];
        std::snprintf(step, sizeof(step), "%.17g", format.step);
        return InvalidArgumentError("block payload: point " + std::to_string(i) + " lies " +
                                    std::to_string(cell[a]) + " grid steps of " + step +
                                    " from the origin in " + kAxes[a] + ", beyond a float's range");
      }
      out.positions()[i][a] = value;
    }
  }
  if (format.planes.features) {
    std::vector<Feature> tags = DecodeTags(point_count, coder);
    std::copy(tags.begin(), tags.end(), out.features().begin());
  }
  if (format.planes.normals) {
    std::vector<GridPoint> local(point_count);
    for (size_t i = 0; i < point_count; ++i) {
      local[i] = {MortonX(codes[i]), MortonY(codes[i]), MortonZ(codes[i])};
    }
    std::vector<Vec3f> normals = DecodeNormals(local, out.features(), format.normals, coder);
    std::copy(normals.begin(), normals.end(), out.normals().begin());
  }
  if (coder.overrun()) {
    return InvalidArgumentError("block payload: the coded planes need more bytes than the " +
                                std::to_string(payload.size()) + " the block has");
  }
  return out;
}

}  // namespace pcm::codec
