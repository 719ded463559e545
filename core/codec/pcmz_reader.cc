// PcmzReader: frames checked one by one, blocks decoded as they come.
#include <chrono>
#include <string>

#include "core/codec/pcmz_stream.h"

namespace pcm::codec {

namespace {

using Clock = std::chrono::steady_clock;

std::string At(uint64_t offset) { return "byte " + std::to_string(offset); }

}  // namespace

Status PcmzReader::Fill(std::span<uint8_t> out, const std::string& what) {
  PCM_ASSIGN_OR_RETURN(size_t got, source_->Read(out));
  offset_ += got;
  if (got < out.size()) {
    return InvalidArgumentError(At(offset_) + ": the stream ends inside " + what + " (" +
                                std::to_string(out.size() - got) + " bytes short)");
  }
  return Status::Ok();
}

Status PcmzReader::Fail(Status status) {
  error_ = status;
  return status;
}

Result<std::unique_ptr<PcmzReader>> PcmzReader::Open(std::unique_ptr<ByteSource> bytes) {
  std::unique_ptr<PcmzReader> reader(new PcmzReader(std::move(bytes)));
  uint8_t preamble[kPreambleSize];
  PCM_RETURN_IF_ERROR(reader->Fill(preamble, "the preamble"));
  PCM_RETURN_IF_ERROR(CheckPreamble(preamble));
  PCM_ASSIGN_OR_RETURN(Frame frame, reader->ReadFrame());
  if (frame.head.kind != FrameKind::kHeader) {
    return InvalidArgumentError(At(frame.offset) + ": the first frame is not the header");
  }
  Result<PcmzHeader> header = ParseHeaderBody(frame.body);
  if (!header.ok()) return header.status().WithContext(At(frame.offset));
  reader->header_ = std::move(*header);
  return reader;
}

Result<PcmzReader::Frame> PcmzReader::ReadFrame() {
  Frame frame;
  frame.offset = offset_;
  const std::string where = blocks_ == 0 && header_.max_block_points == 0
                                ? std::string("the header frame")
                                : "frame " + std::to_string(blocks_ + 1);
  uint8_t head[kFrameHeadSize];
  PCM_RETURN_IF_ERROR(Fill(head, where));
  Result<FrameHead> parsed = ParseFrameHead(head, header_.max_block_points);
  if (!parsed.ok()) return parsed.status().WithContext(At(frame.offset));
  frame.head = *parsed;
  if (frame.head.kind == FrameKind::kBlock && header_.max_block_points == 0) {
    return InvalidArgumentError(At(frame.offset) + ": a block before the header");
  }
  // The length is bounded by its kind's limit (a few MiB at most) before this allocation.
  std::vector<uint8_t> whole(kFrameHeadSize + frame.head.length + kFrameTailSize);
  std::copy(head, head + kFrameHeadSize, whole.begin());
  PCM_RETURN_IF_ERROR(Fill(std::span(whole).subspan(kFrameHeadSize), where));
  if (Status crc = CheckFrameCrc(whole); !crc.ok()) return crc.WithContext(At(frame.offset));
  frame.body.assign(whole.begin() + kFrameHeadSize, whole.end() - kFrameTailSize);
  return frame;
}

Result<PointBatch> PcmzReader::Next() {
  if (error_) return *error_;
  if (ended_) return PointBatch(header_.format.planes);
  Result<Frame> frame = ReadFrame();
  if (!frame.ok()) return Fail(frame.status());
  const std::string block = "block " + std::to_string(blocks_);
  switch (frame->head.kind) {
    case FrameKind::kHeader:
      return Fail(InvalidArgumentError(At(frame->offset) + ": a second header frame"));
    case FrameKind::kEnd: {
      Result<EndTotals> totals = ParseEndBody(frame->body);
      if (!totals.ok()) return Fail(totals.status().WithContext(At(frame->offset)));
      if (totals->total_points != points_ || totals->block_count != blocks_) {
        return Fail(InvalidArgumentError(
            At(frame->offset) + ": the end frame counts " + std::to_string(totals->total_points) +
            " points in " + std::to_string(totals->block_count) + " blocks; the stream has " +
            std::to_string(points_) + " in " + std::to_string(blocks_)));
      }
      if (header_.total_points != 0 && header_.total_points != points_) {
        return Fail(InvalidArgumentError(At(frame->offset) + ": the header declares " +
                                         std::to_string(header_.total_points) +
                                         " points; the blocks hold " + std::to_string(points_)));
      }
      uint8_t extra;
      Result<size_t> after = source_->Read(std::span(&extra, 1));
      if (!after.ok()) return Fail(after.status());
      if (*after != 0) {
        return Fail(InvalidArgumentError(At(offset_) + ": data after the end frame"));
      }
      ended_ = true;
      return PointBatch(header_.format.planes);
    }
    case FrameKind::kBlock:
      break;
  }
  const std::vector<uint8_t>& body = frame->body;
  if (body.size() < 4) {
    return Fail(InvalidArgumentError(At(frame->offset) + ": " + block + ": no point count"));
  }
  const uint32_t count = uint32_t{body[0]} | uint32_t{body[1]} << 8 | uint32_t{body[2]} << 16 |
                         uint32_t{body[3]} << 24;
  if (count == 0 || count > header_.max_block_points) {
    return Fail(InvalidArgumentError(At(frame->offset) + ": " + block + ": " +
                                     std::to_string(count) + " points, not in 1.." +
                                     std::to_string(header_.max_block_points)));
  }
  if (header_.total_points != 0 && points_ + count > header_.total_points) {
    return Fail(InvalidArgumentError(At(frame->offset) + ": " + block + ": more points than the " +
                                     std::to_string(header_.total_points) +
                                     " the header declares"));
  }
  const Clock::time_point start = Clock::now();
  Result<PointBatch> points = DecodeBlock(std::span(body).subspan(4), count, header_.format);
  seconds_decoding_ += std::chrono::duration<double>(Clock::now() - start).count();
  if (!points.ok()) return Fail(points.status().WithContext(At(frame->offset) + ": " + block));
  ++blocks_;
  points_ += count;
  return points;
}

}  // namespace pcm::codec
