#include "server/pcmz_upload.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "core/codec/pcmz_stream.h"

namespace pcm::server {
// The pieces after the header as one byte stream, ended by the end marker.
class PcmzStreamSource::Pieces {
 public:
  explicit Pieces(RequestReader& reader) : reader_(reader) {}

  Result<size_t> Read(std::span<uint8_t> out) {
    size_t done = 0;
    while (done < out.size()) {
      if (at_ == piece_.size()) {
        PCM_ASSIGN_OR_RETURN(const bool more, NextPiece());
        if (!more) break;
        continue;
      }
      const size_t n = std::min(out.size() - done, piece_.size() - at_);
      std::memcpy(out.data() + done, piece_.data() + at_, n);
      at_ += n;
      done += n;
    }
    return done;
  }

  // What a reader's error becomes on the wire: a failure of the pieces themselves (the call's
  // end, a message out of place) as it is; the reader's verdict on the bytes (which names the
  // byte and the block) INVALID_ARGUMENT: a CRC that fails is DATA_LOSS in the codec.
  Status WireError(const Status& reader_error) const {
    if (failure_) return *failure_;
    return InvalidArgumentError("pcmz input: " + reader_error.message());
  }

 private:
  // The next piece into piece_: false at the end marker.
  Result<bool> NextPiece() {
    if (ended_) return false;
    v1::JobRequest request;
    Result<bool> got = reader_.Read(&request);
    if (!got.ok()) return Fail(got.status());
    if (!*got) {
      return Fail(InvalidArgumentError(fmt::format(
          "the input stream closed after {} .pcmz pieces without an end marker", pieces_)));
    }
    switch (request.kind_case()) {
      case v1::JobRequest::kPcmz:
        piece_ = std::move(*request.mutable_pcmz());
        at_ = 0;
        ++pieces_;
        return true;
      case v1::JobRequest::kEnd:
        ended_ = true;
        return false;
      case v1::JobRequest::kHeader:
        return Fail(InvalidArgumentError(fmt::format(
            "a second header after {} .pcmz pieces: send the header once, first", pieces_)));
      case v1::JobRequest::kChunk:
        return Fail(InvalidArgumentError(
            fmt::format("a point chunk after {} .pcmz pieces: the header set pcmz_input, so the "
                        "input is a .pcmz stream",
                        pieces_)));
      case v1::JobRequest::KIND_NOT_SET:
        break;
    }
    return Fail(InvalidArgumentError(fmt::format(
        "message {} of the stream is empty (no header, piece or end marker)", pieces_ + 2)));
  }

  Status Fail(Status status) {
    failure_ = status;
    return status;
  }

  RequestReader& reader_;
  std::string piece_;
  size_t at_ = 0;
  uint64_t pieces_ = 0;
  bool ended_ = false;
  std::optional<Status> failure_;
};

class PcmzStreamSource::PieceBytes final : public codec::ByteSource {
 public:
  explicit PieceBytes(Pieces& pieces) : pieces_(pieces) {}
  Result<size_t> Read(std::span<uint8_t> out) override { return pieces_.Read(out); }

 private:
  Pieces& pieces_;
};

Result<std::unique_ptr<UploadSource>> OpenUpload(RequestReader& reader, const v1::JobHeader& header,
                                                 StreamSourceOptions options) {
  if (!header.pcmz_input()) {
    return std::unique_ptr<UploadSource>(
        std::make_unique<StreamSource>(reader, std::move(options)));
  }
  if (header.cloud().format().empty()) options.info.format.clear();
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzStreamSource> source,
                       PcmzStreamSource::Open(reader, std::move(options)));
  return std::unique_ptr<UploadSource>(std::move(source));
}

Result<std::unique_ptr<PcmzStreamSource>> PcmzStreamSource::Open(RequestReader& reader,
                                                                 StreamSourceOptions options) {
  auto pieces = std::make_unique<Pieces>(reader);
  Result<std::unique_ptr<codec::PcmzReader>> opened =
      codec::PcmzReader::Open(std::make_unique<PieceBytes>(*pieces));
  if (!opened.ok()) return pieces->WireError(opened.status());
  const uint64_t total = (*opened)->header().total_points;
  if (total != 0 && options.declared_count && total != *options.declared_count) {
    return InvalidArgumentError(fmt::format("the header declared {} points, the .pcmz header {}",
                                            *options.declared_count, total));
  }
  if (total != 0 && options.max_points > 0 && total > options.max_points) {
    return ResourceExhaustedError(
        fmt::format("the .pcmz header declares {} points, over this server's limit of {} points "
                    "a job (--max-points-per-job)",
                    total, options.max_points));
  }
  return std::unique_ptr<PcmzStreamSource>(
      new PcmzStreamSource(std::move(pieces), std::move(*opened), std::move(options)));
}

PcmzStreamSource::PcmzStreamSource(std::unique_ptr<Pieces> pieces,
                                   std::unique_ptr<codec::PcmzReader> reader,
                                   StreamSourceOptions options)
    : pieces_(std::move(pieces)),
      reader_(std::move(reader)),
      options_(std::move(options)),
      blocks_(options_) {
  const codec::PcmzHeader& header = reader_->header();
  info_.format =
      options_.info.format.empty() ? fmt::format("pcmz {}", header.version) : options_.info.format;
  info_.attributes.normals = options_.info.attributes.normals && header.format.planes.normals;
  info_.attributes.features = options_.info.attributes.features && header.format.planes.features;
  info_.point_count = options_.info.point_count;
  if (!info_.point_count && header.total_points != 0 && header.total_points <= kMaxReserveHint) {
    info_.point_count = header.total_points;
  }
  info_.comments = header.comments;
  info_.origin = header.origin;
}

PcmzStreamSource::~PcmzStreamSource() = default;

uint64_t PcmzStreamSource::points_read() const { return blocks_.points(); }

Result<PointBatch> PcmzStreamSource::Next() {
  if (!error_.ok()) return error_;
  if (ended_) return PointBatch(info_.attributes);
  Result<PointBatch> next = NextUnchecked();
  if (!next.ok()) error_ = next.status();
  return next;
}

Result<PointBatch> PcmzStreamSource::NextUnchecked() {
  Result<PointBatch> block = reader_->Next();
  if (!block.ok()) return pieces_->WireError(block.status());
  if (block->empty()) {
    PCM_RETURN_IF_ERROR(blocks_.CheckEnd());
    if (blocks_.points() == 0) return InvalidArgumentError("the input stream holds no points");
    ended_ = true;
    return PointBatch(info_.attributes);
  }
  PCM_RETURN_IF_ERROR(blocks_.Count(block->size(), fmt::format("block {}", blocks_.chunks())));
  if (block->attributes() == info_.attributes) return block;
  PointBatch points(info_.attributes);
  points.Reserve(block->size());
  points.AppendAll(*block);
  return points;
}

}  // namespace pcm::server
