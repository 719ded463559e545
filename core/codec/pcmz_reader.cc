// PcmzReader: frames checked one by one, blocks decoded as they come.
#include <chrono>
#include <string>

#include <tbb/parallel_for.h>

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
  PCM_ASSIGN_OR_RETURN(Frame frame, reader->ReadFrame(0));
  if (frame.head.kind != FrameKind::kHeader) {
    return InvalidArgumentError(At(frame.offset) + ": the first frame is not the header");
  }
  Result<PcmzHeader> header = ParseHeaderBody(frame.body);
  if (!header.ok()) return header.status().WithContext(At(frame.offset));
  reader->header_ = std::move(*header);
  return reader;
}

Result<PcmzReader::Frame> PcmzReader::ReadFrame(uint64_t block_index) {
  Frame frame;
  frame.offset = offset_;
  const bool first = header_.max_block_points == 0;
  const std::string block = "block " + std::to_string(block_index);
  uint8_t head[kFrameHeadSize];
  PCM_RETURN_IF_ERROR(Fill(head, first ? "the header frame" : "the frame of " + block));
  Result<FrameHead> parsed = ParseFrameHead(head, header_.max_block_points);
  if (!parsed.ok()) return parsed.status().WithContext(At(frame.offset));
  frame.head = *parsed;
  if (frame.head.kind == FrameKind::kBlock && first) {
    return InvalidArgumentError(At(frame.offset) + ": a block before the header");
  }
  // Errors from here on name the frame by what it says it is.
  const std::string where = frame.head.kind == FrameKind::kBlock ? block
                            : frame.head.kind == FrameKind::kEnd ? std::string("the end frame")
                                                                 : std::string("the header frame");
  // The length is bounded by its kind's limit (a few MiB at most) before this allocation.
  std::vector<uint8_t> whole(kFrameHeadSize + frame.head.length + kFrameTailSize);
  std::copy(head, head + kFrameHeadSize, whole.begin());
  PCM_RETURN_IF_ERROR(Fill(std::span(whole).subspan(kFrameHeadSize), where));
  if (Status crc = CheckFrameCrc(whole); !crc.ok()) {
    return crc.WithContext(At(frame.offset) + ": " + where);
  }
  frame.body.assign(whole.begin() + kFrameHeadSize, whole.end() - kFrameTailSize);
  return frame;
}

Result<PointBatch> PcmzReader::EndOfStream(const Frame& frame) {
  Result<EndTotals> totals = ParseEndBody(frame.body);
  if (!totals.ok()) return Fail(totals.status().WithContext(At(frame.offset)));
  if (totals->total_points != points_ || totals->block_count != blocks_) {
    return Fail(InvalidArgumentError(
        At(frame.offset) + ": the end frame counts " + std::to_string(totals->total_points) +
        " points in " + std::to_string(totals->block_count) + " blocks; the stream has " +
        std::to_string(points_) + " in " + std::to_string(blocks_)));
  }
  if (header_.total_points != 0 && header_.total_points != points_) {
    return Fail(InvalidArgumentError(At(frame.offset) + ": the header declares " +
                                     std::to_string(header_.total_points) +
                                     " points; the blocks hold " + std::to_string(points_)));
  }
  uint8_t extra;
  Result<size_t> after = source_->Read(std::span(&extra, 1));
  if (!after.ok()) return Fail(after.status());
  if (*after != 0) return Fail(InvalidArgumentError(At(offset_) + ": data after the end frame"));
  ended_ = true;
  return PointBatch(header_.format.planes);
}

void PcmzReader::ReadAhead() {
  struct Job {
    Frame frame;
    uint32_t count = 0;
    uint64_t index = 0;
  };
  std::vector<Job> jobs;
  std::optional<Status> stop;  // the error that ends the batch, after its good blocks
  uint64_t declared = points_;
  while (jobs.size() < kBlocksAtOnce) {
    Result<Frame> frame = ReadFrame(blocks_ + jobs.size());
    if (!frame.ok()) {
      stop = frame.status();
      break;
    }
    if (frame->head.kind == FrameKind::kEnd) {
      end_frame_ = std::move(*frame);
      break;
    }
    const std::string block = "block " + std::to_string(blocks_ + jobs.size());
    if (frame->head.kind == FrameKind::kHeader) {
      stop = InvalidArgumentError(At(frame->offset) + ": a second header frame");
      break;
    }
    const std::vector<uint8_t>& body = frame->body;
    uint32_t count = 0;
    if (body.size() >= 4) {
      count = uint32_t{body[0]} | uint32_t{body[1]} << 8 | uint32_t{body[2]} << 16 |
              uint32_t{body[3]} << 24;
    }
    if (count == 0 || count > header_.max_block_points) {
      stop = InvalidArgumentError(At(frame->offset) + ": " + block + ": " + std::to_string(count) +
                                  " points, not in 1.." + std::to_string(header_.max_block_points));
      break;
    }
    if (header_.total_points != 0 && declared + count > header_.total_points) {
      stop = InvalidArgumentError(At(frame->offset) + ": " + block + ": more points than the " +
                                  std::to_string(header_.total_points) + " the header declares");
      break;
    }
    declared += count;
    jobs.push_back({std::move(*frame), count, blocks_ + jobs.size()});
  }
  std::vector<Result<PointBatch>> decoded;
  decoded.reserve(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) decoded.emplace_back(InternalError("not decoded"));
  const Clock::time_point start = Clock::now();
  tbb::parallel_for(size_t{0}, jobs.size(), [&](size_t j) {
    const Job& job = jobs[j];
    decoded[j] = DecodeBlock(std::span(job.frame.body).subspan(4), job.count, header_.format);
    if (!decoded[j].ok()) {
      decoded[j] = decoded[j].status().WithContext(At(job.frame.offset) + ": block " +
                                                   std::to_string(job.index));
    }
  });
  seconds_decoding_ += std::chrono::duration<double>(Clock::now() - start).count();
  for (Result<PointBatch>& block : decoded) ready_.push_back(std::move(block));
  if (stop) ready_.push_back(*stop);
}

Result<PointBatch> PcmzReader::Next() {
  if (error_) return *error_;
  if (ended_) return PointBatch(header_.format.planes);
  if (ready_.empty() && !end_frame_) ReadAhead();
  if (ready_.empty()) return EndOfStream(*end_frame_);
  Result<PointBatch> block = std::move(ready_.front());
  ready_.pop_front();
  if (!block.ok()) return Fail(block.status());
  ++blocks_;
  points_ += block->size();
  return block;
}

}  // namespace pcm::codec
