// Writing and reading whole .pcmz streams (docs/pcmz-format.md): the encoder takes points in
// chunks and hands out frames as blocks fill, so a server can send them as its tiles finish; the
// reader takes bytes from any source and gives a block's points at a time, checking every frame
// before it decodes it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/codec/pcmz_format.h"

namespace pcm::codec {

struct PcmzEncodeOptions {
  Attributes planes;           // the planes to carry: normals, tags
  std::optional<double> step;  // the grid step; unset: DerivedStep of the first block
  double normal_tolerance_degrees = 10;
  uint32_t block_points = 65536;  // points a block (1 .. kMaxBlockPoints)
  Vec3d origin = Vec3d::Zero();
  uint64_t original_points = 0;  // 0: not recorded
  std::vector<std::string> comments;
};

// The default grid step as a share of the point spacing: on the bunny at 10 %, 1/10 costs the
// refined cloud 0.04 dB of D1 (1/8: 0.06, 1/6: 0.10).
inline constexpr double kStepPerSpacing = 1.0 / 10;

// The default grid step for a cloud whose first points are `positions`: kStepPerSpacing of the
// median distance from a point to its nearest neighbour (over up to 4096 points spread through
// them), and no finer than a float's resolution at the points' largest coordinate. REQUIRES: not
// empty.
double DerivedStep(std::span<const Vec3f> positions);

// INVALID_ARGUMENT naming the option for values the format cannot hold.
Status ValidateEncodeOptions(const PcmzEncodeOptions& options);

class PcmzEncoder {
 public:
  // Receives the stream's bytes in order: the preamble and header with the first block, then a
  // frame at a time. An error it returns stops the encoder and is returned by the call.
  using Emit = std::function<Status(std::vector<uint8_t> bytes)>;

  // REQUIRES: ValidateEncodeOptions(options) is OK.
  PcmzEncoder(PcmzEncodeOptions options, Emit emit);

  // Buffers `chunk` (which carries at least the planes; its normals need not be unit but must
  // not be zero), coding each block as it fills. INVALID_ARGUMENT for a non-finite position or
  // zero normal (naming the point's index in the stream), FAILED_PRECONDITION for a chunk
  // lacking a plane.
  Status Add(const PointBatch& chunk);
  // Codes what is buffered, then the end frame. An empty stream still gets a header (with the
  // step the options give, or 1).
  Status Finish();

  // The header as written; the step is known once the first block is coded.
  const PcmzHeader& header() const { return header_; }
  uint64_t points() const { return points_; }
  uint64_t blocks() const { return blocks_; }
  uint64_t bytes() const { return bytes_; }
  double seconds_coding() const { return seconds_coding_; }

 private:
  // Blocks coded at once (in parallel) before they are sent: a stream's first block leaves once
  // this many are full, or at Finish.
  static constexpr size_t kBlocksAtOnce = 4;

  std::vector<size_t> BlockEnds() const;
  Status Seal();
  Status EmitBlock(uint32_t count, const Result<std::vector<uint8_t>>& payload);
  Status Send(std::vector<uint8_t> bytes);

  PcmzEncodeOptions options_;
  Emit emit_;
  PcmzHeader header_;
  bool header_sent_ = false;
  PointBatch pending_;
  uint64_t points_ = 0, blocks_ = 0, bytes_ = 0, added_ = 0;
  double seconds_coding_ = 0;
  std::optional<Status> error_;
};

// Where a reader's bytes come from: a file, a stream of messages.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Fills `out` from the next bytes; returns how many it filled (fewer only at the end).
  virtual Result<size_t> Read(std::span<uint8_t> out) = 0;
};

class PcmzReader {
 public:
  // Reads the preamble and the header. Errors say the byte offset and what was wrong.
  static Result<std::unique_ptr<PcmzReader>> Open(std::unique_ptr<ByteSource> bytes);

  const PcmzHeader& header() const { return header_; }
  // The next block's points (positions as offsets from header().origin), or an empty batch once
  // the end frame is read and the totals agree. Errors name the block and its byte offset: a
  // stream cut short, a frame whose CRC fails, a payload that does not decode to its count, a
  // count that lies. After an error the reader is finished.
  Result<PointBatch> Next();

  uint64_t blocks() const { return blocks_; }
  uint64_t points() const { return points_; }
  uint64_t bytes() const { return offset_; }
  double seconds_decoding() const { return seconds_decoding_; }

 private:
  explicit PcmzReader(std::unique_ptr<ByteSource> bytes) : source_(std::move(bytes)) {}
  struct Frame {
    FrameHead head;
    uint64_t offset;            // of its kind byte
    std::vector<uint8_t> body;  // without the CRC
  };
  // Blocks read and decoded at once (in parallel) when the reader runs out of decoded ones.
  static constexpr size_t kBlocksAtOnce = 4;

  // Reads and checks the next frame; `block_index` is the one it has if it is a block, which
  // every error names.
  Result<Frame> ReadFrame(uint64_t block_index);
  // Reads up to kBlocksAtOnce block frames (and the end frame, if it comes), checks their
  // counts, and decodes them in parallel into ready_, errors in their place.
  void ReadAhead();
  Result<PointBatch> EndOfStream(const Frame& frame);
  Status Fill(std::span<uint8_t> out, const std::string& what);
  Status Fail(Status status);

  std::unique_ptr<ByteSource> source_;
  PcmzHeader header_;
  uint64_t offset_ = 0, blocks_ = 0, points_ = 0;
  double seconds_decoding_ = 0;
  bool ended_ = false;
  std::optional<Status> error_;
  std::deque<Result<PointBatch>> ready_;  // decoded blocks (or the error) not handed out yet
  std::optional<Frame> end_frame_;        // read ahead, checked once ready_ is empty
};

}  // namespace pcm::codec
