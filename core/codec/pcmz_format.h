// The .pcmz container (docs/pcmz-format.md): a preamble, then frames, each one a kind byte, a
// 32-bit length, its body and a CRC-32C, so that a reader checks each frame before it trusts a
// field of it, and decodes block by block as bytes arrive:
//
//   "PCMZ" version(1) | H header | B block | B block | ... | E end
//
// Every number is little-endian. This file holds the frames' layout; pcmz_stream.h writes and
// reads whole streams.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/codec/block_codec.h"
#include "core/geometry/point_batch.h"

namespace pcm::codec {

inline constexpr char kMagic[4] = {'P', 'C', 'M', 'Z'};
inline constexpr uint8_t kVersion = 1;
inline constexpr size_t kPreambleSize = 5;   // magic and version
inline constexpr size_t kFrameHeadSize = 5;  // kind and length
inline constexpr size_t kFrameTailSize = 4;  // CRC-32C of kind, length and body

enum class FrameKind : uint8_t { kHeader = 'H', kBlock = 'B', kEnd = 'E' };

// Bounds a reader holds every frame to before it allocates for it.
inline constexpr uint32_t kMaxBlockPoints = uint32_t{1} << 18;
inline constexpr uint32_t kMaxHeaderBytes = uint32_t{1} << 20;
// A block's body is at most this many bytes a point, plus kBlockSlackBytes: far above what any
// cloud costs (a few bytes a point at the finest grid), so only a lying length exceeds it.
inline constexpr uint32_t kMaxBlockBytesPerPoint = 128;
inline constexpr uint32_t kBlockSlackBytes = 4096;

struct PcmzHeader {
  uint8_t version = kVersion;
  BlockFormat format;                 // step, planes, normal coding
  Vec3d origin = Vec3d::Zero();       // positions are offsets from it (core/io/origin.h)
  uint64_t original_points = 0;       // the dense cloud's count a compact one came from; 0: unknown
  uint64_t total_points = 0;          // the points of all blocks; 0: not known when it was written
  uint32_t max_block_points = 0;      // no block holds more (1 .. kMaxBlockPoints)
  std::vector<std::string> comments;  // the cloud's header comments, as PLY carries them
};

// The preamble and the header frame.
std::vector<uint8_t> HeaderBytes(const PcmzHeader& header);
// A block frame of `point_count` points whose body is `payload`.
std::vector<uint8_t> BlockFrame(uint32_t point_count, std::span<const uint8_t> payload);
// The end frame, with the stream's totals.
std::vector<uint8_t> EndFrame(uint64_t total_points, uint64_t block_count);

// Checks the 5-byte preamble: INVALID_ARGUMENT for another magic, or for a version this build
// does not read (naming it and the one it reads).
Status CheckPreamble(std::span<const uint8_t> preamble);

struct FrameHead {
  FrameKind kind;
  uint32_t length;  // of the body
};
// Parses a frame's kind and length, refusing an unknown kind or a length over what that kind may
// have (`max_block_points` bounds a block's; 0 before the header is read).
Result<FrameHead> ParseFrameHead(std::span<const uint8_t> head, uint32_t max_block_points);
// Checks a whole frame's CRC: DATA_LOSS when it does not match.
Status CheckFrameCrc(std::span<const uint8_t> frame);

// Parses a header frame's body: every field checked (a step that is not positive and finite,
// unknown planes, a tolerance or bit count out of range, a block size over kMaxBlockPoints,
// comments that overrun the body) with the field named.
Result<PcmzHeader> ParseHeaderBody(std::span<const uint8_t> body);

struct EndTotals {
  uint64_t total_points = 0;
  uint64_t block_count = 0;
};
Result<EndTotals> ParseEndBody(std::span<const uint8_t> body);

}  // namespace pcm::codec
