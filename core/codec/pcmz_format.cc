#include "core/codec/pcmz_format.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "core/codec/crc32c.h"

namespace pcm::codec {

namespace {

// Little-endian writing and bounds-checked reading of the frames' fields.
// Appends `more` to `bytes` (resize and copy: GCC 12 misreads a vector insert of a span here).
void Append(std::vector<uint8_t>& bytes, std::span<const uint8_t> more) {
  if (more.empty()) return;
  const size_t at = bytes.size();
  bytes.resize(at + more.size());
  std::memcpy(bytes.data() + at, more.data(), more.size());
}

class Writer {
 public:
  void U8(uint8_t v) { bytes.push_back(v); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
  void F32(float v) { U32(std::bit_cast<uint32_t>(v)); }
  void Varint(uint64_t v) {
    while (v >= 0x80) {
      U8(static_cast<uint8_t>(v | 0x80));
      v >>= 7;
    }
    U8(static_cast<uint8_t>(v));
  }
  std::vector<uint8_t> bytes;
};

class Reader {
 public:
  Reader(std::span<const uint8_t> bytes, const char* what) : bytes_(bytes), what_(what) {}
  Result<uint64_t> Uint(int size, const char* field) {
    if (bytes_.size() - at_ < size_t(size)) return Truncated(field);
    uint64_t v = 0;
    for (int i = 0; i < size; ++i) v |= uint64_t{bytes_[at_ + i]} << (8 * i);
    at_ += size;
    return v;
  }
  Result<double> F64(const char* field) {
    PCM_ASSIGN_OR_RETURN(uint64_t bits, Uint(8, field));
    return std::bit_cast<double>(bits);
  }
  Result<float> F32(const char* field) {
    PCM_ASSIGN_OR_RETURN(uint64_t bits, Uint(4, field));
    return std::bit_cast<float>(static_cast<uint32_t>(bits));
  }
  Result<uint64_t> Varint(const char* field) {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      PCM_ASSIGN_OR_RETURN(uint64_t byte, Uint(1, field));
      v |= (byte & 0x7F) << shift;
      if ((byte & 0x80) == 0) return v;
    }
    return Error(std::string(field) + " runs over 10 bytes");
  }
  Result<std::string> Text(size_t size, const char* field) {
    if (bytes_.size() - at_ < size) return Truncated(field);
    std::string text(reinterpret_cast<const char*>(bytes_.data() + at_), size);
    at_ += size;
    return text;
  }
  size_t left() const { return bytes_.size() - at_; }
  Status Error(const std::string& message) const {
    return InvalidArgumentError(std::string(what_) + ": " + message);
  }

 private:
  Status Truncated(const char* field) const {
    return Error(std::string("ends inside its ") + field + " (byte " + std::to_string(at_) +
                 " of its body)");
  }
  std::span<const uint8_t> bytes_;
  size_t at_ = 0;
  const char* what_;
};

std::vector<uint8_t> Frame(FrameKind kind, std::span<const uint8_t> body) {
  Writer w;
  w.U8(static_cast<uint8_t>(kind));
  w.U32(static_cast<uint32_t>(body.size()));
  Append(w.bytes, body);
  w.U32(Crc32c(w.bytes));
  return std::move(w.bytes);
}

constexpr uint8_t kNormalsPlane = 1, kFeaturesPlane = 2, kKnownPlanes = 3;

}  // namespace

std::vector<uint8_t> HeaderBytes(const PcmzHeader& header) {
  Writer body;
  const Attributes& planes = header.format.planes;
  body.U8((planes.normals ? kNormalsPlane : 0) | (planes.features ? kFeaturesPlane : 0));
  body.F64(header.format.step);
  for (int a = 0; a < 3; ++a) body.F64(header.origin[a]);
  body.U64(header.original_points);
  body.U64(header.total_points);
  body.U32(header.max_block_points);
  body.F32(static_cast<float>(header.format.normals.tolerance_degrees));
  body.U8(static_cast<uint8_t>(header.format.normals.bits));
  body.Varint(header.comments.size());
  for (const std::string& comment : header.comments) {
    body.Varint(comment.size());
    Append(body.bytes, std::span(reinterpret_cast<const uint8_t*>(comment.data()), comment.size()));
  }
  Writer out;
  for (char c : kMagic) out.U8(static_cast<uint8_t>(c));
  out.U8(header.version);
  Append(out.bytes, Frame(FrameKind::kHeader, body.bytes));
  return std::move(out.bytes);
}

std::vector<uint8_t> BlockFrame(uint32_t point_count, std::span<const uint8_t> payload) {
  Writer body;
  body.U32(point_count);
  Append(body.bytes, payload);
  return Frame(FrameKind::kBlock, body.bytes);
}

std::vector<uint8_t> EndFrame(uint64_t total_points, uint64_t block_count) {
  Writer body;
  body.U64(total_points);
  body.U64(block_count);
  return Frame(FrameKind::kEnd, body.bytes);
}

Status CheckPreamble(std::span<const uint8_t> preamble) {
  if (preamble.size() < kPreambleSize || std::memcmp(preamble.data(), kMagic, 4) != 0) {
    return InvalidArgumentError("not a .pcmz stream: it does not start with 'PCMZ'");
  }
  if (preamble[4] != kVersion) {
    return InvalidArgumentError("format version " + std::to_string(preamble[4]) +
                                " is not one this build reads (it reads version " +
                                std::to_string(kVersion) + ")");
  }
  return Status::Ok();
}

Result<FrameHead> ParseFrameHead(std::span<const uint8_t> head, uint32_t max_block_points) {
  const uint8_t kind = head[0];
  uint32_t length = 0;
  for (int i = 0; i < 4; ++i) length |= uint32_t{head[1 + i]} << (8 * i);
  uint64_t limit = 0;
  switch (static_cast<FrameKind>(kind)) {
    case FrameKind::kHeader:
      limit = kMaxHeaderBytes;
      break;
    case FrameKind::kBlock:
      limit = 4 + uint64_t{max_block_points} * kMaxBlockBytesPerPoint + kBlockSlackBytes;
      break;
    case FrameKind::kEnd:
      limit = 16;
      break;
    default:
      return InvalidArgumentError("unknown frame kind " + std::to_string(kind) +
                                  " (expected 'H', 'B' or 'E')");
  }
  if (length > limit) {
    return InvalidArgumentError("frame '" + std::string(1, char(kind)) + "' declares " +
                                std::to_string(length) + " bytes, more than the " +
                                std::to_string(limit) + " it may have");
  }
  return FrameHead{static_cast<FrameKind>(kind), length};
}

Status CheckFrameCrc(std::span<const uint8_t> frame) {
  const size_t body_end = frame.size() - kFrameTailSize;
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) stored |= uint32_t{frame[body_end + i]} << (8 * i);
  const uint32_t computed = Crc32c(frame.first(body_end));
  if (stored != computed) {
    return DataLossError("CRC-32C mismatch (stored " + std::to_string(stored) + ", computed " +
                         std::to_string(computed) + "): the frame is corrupted");
  }
  return Status::Ok();
}

Result<PcmzHeader> ParseHeaderBody(std::span<const uint8_t> body) {
  Reader r(body, "header");
  PcmzHeader h;
  PCM_ASSIGN_OR_RETURN(uint64_t planes, r.Uint(1, "planes"));
  if (planes & ~uint64_t{kKnownPlanes}) {
    return r.Error("planes " + std::to_string(planes) + " name a plane version 1 does not have");
  }
  h.format.planes = {.normals = (planes & kNormalsPlane) != 0,
                     .features = (planes & kFeaturesPlane) != 0};
  PCM_ASSIGN_OR_RETURN(h.format.step, r.F64("step"));
  if (!(h.format.step > 0) || !std::isfinite(h.format.step)) {
    return r.Error("step " + std::to_string(h.format.step) + " is not a positive number");
  }
  static const char* kOrigin[3] = {"origin x", "origin y", "origin z"};
  for (int a = 0; a < 3; ++a) {
    PCM_ASSIGN_OR_RETURN(h.origin[a], r.F64(kOrigin[a]));
    if (!std::isfinite(h.origin[a])) return r.Error(std::string(kOrigin[a]) + " is not finite");
  }
  PCM_ASSIGN_OR_RETURN(h.original_points, r.Uint(8, "original point count"));
  PCM_ASSIGN_OR_RETURN(h.total_points, r.Uint(8, "point count"));
  PCM_ASSIGN_OR_RETURN(uint64_t block_points, r.Uint(4, "block size"));
  if (block_points == 0 || block_points > kMaxBlockPoints) {
    return r.Error("block size " + std::to_string(block_points) + " is not in 1.." +
                   std::to_string(kMaxBlockPoints));
  }
  h.max_block_points = static_cast<uint32_t>(block_points);
  PCM_ASSIGN_OR_RETURN(float tolerance, r.F32("normal tolerance"));
  if (!(tolerance > 0 && tolerance <= 90)) {
    return r.Error("normal tolerance " + std::to_string(tolerance) + "° is not in (0, 90]");
  }
  h.format.normals.tolerance_degrees = tolerance;
  PCM_ASSIGN_OR_RETURN(uint64_t bits, r.Uint(1, "normal bits"));
  if (bits < 4 || bits > 16)
    return r.Error("normal bits " + std::to_string(bits) + " not in 4..16");
  h.format.normals.bits = static_cast<int>(bits);
  PCM_ASSIGN_OR_RETURN(uint64_t comments, r.Varint("comment count"));
  if (comments > r.left()) {
    return r.Error(std::to_string(comments) + " comments cannot fit in the " +
                   std::to_string(r.left()) + " bytes left");
  }
  for (uint64_t c = 0; c < comments; ++c) {
    PCM_ASSIGN_OR_RETURN(uint64_t size, r.Varint("comment length"));
    if (size > r.left()) {
      return r.Error("comment " + std::to_string(c) + " of " + std::to_string(size) +
                     " bytes runs past the header");
    }
    PCM_ASSIGN_OR_RETURN(std::string text, r.Text(size, "comment"));
    if (text.find_first_of("\r\n") != std::string::npos) {
      return r.Error("comment " + std::to_string(c) + " holds a line break");
    }
    h.comments.push_back(std::move(text));
  }
  if (r.left() != 0) return r.Error(std::to_string(r.left()) + " bytes after the last field");
  return h;
}

Result<EndTotals> ParseEndBody(std::span<const uint8_t> body) {
  Reader r(body, "end frame");
  EndTotals totals;
  PCM_ASSIGN_OR_RETURN(totals.total_points, r.Uint(8, "point count"));
  PCM_ASSIGN_OR_RETURN(totals.block_count, r.Uint(8, "block count"));
  if (r.left() != 0) return r.Error(std::to_string(r.left()) + " bytes after the last field");
  return totals;
}

}  // namespace pcm::codec
