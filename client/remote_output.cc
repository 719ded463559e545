#include "client/remote_output.h"

#include <span>
#include <vector>

#include <fmt/format.h>

#include "server/wire.h"

namespace pcm::client {

Status OutputReceiver::Take(const v1::JobResponse& response) {
  switch (response.kind_case()) {
    case v1::JobResponse::kOutputHeader:
      return Open(response.output_header());
    case v1::JobResponse::kChunk:
      return TakeChunk(response.chunk());
    case v1::JobResponse::kPcmz:
      return TakePiece(response.pcmz());
    default:
      return Status::Ok();
  }
}

Status OutputReceiver::Open(const v1::OutputHeader& header) {
  if (opened_) return InternalError("the server sent a second output header");
  opened_ = true;
  if (!output_.pcmz_file.empty()) {
    PCM_ASSIGN_OR_RETURN(pcmz_, PcmzFrameWriter::Open(output_.pcmz_file));
    return Status::Ok();
  }
  PCM_ASSIGN_OR_RETURN(sink_, output_.open_sink({std::vector<std::string>(header.comments().begin(),
                                                                          header.comments().end()),
                                                 wire::FromProto(header.origin())}));
  return Status::Ok();
}

Status OutputReceiver::TakeChunk(const v1::PointChunk& chunk) {
  if (!sink_) {
    return InternalError(pcmz_ ? "the server sent point chunks, not the .pcmz asked for"
                               : "the server sent output before its output header");
  }
  const Attributes planes{.normals = true, .features = true};
  Result<PointBatch> batch = wire::DecodeChunk(chunk, planes, planes, {chunks_, points_});
  if (!batch.ok()) return batch.status().WithContext("output");
  ++chunks_;
  points_ += batch->size();
  return sink_->Write(*batch);
}

Status OutputReceiver::TakePiece(const std::string& piece) {
  if (!pcmz_) {
    return InternalError(sink_ ? "the server sent .pcmz pieces, not the chunks asked for"
                               : "the server sent output before its output header");
  }
  return pcmz_->Write(std::span(reinterpret_cast<const uint8_t*>(piece.data()), piece.size()));
}

Status OutputReceiver::Commit(uint64_t points, const std::string& server) {
  if (!opened_) {
    return InternalError(fmt::format("{}: the call ended OK without output", server));
  }
  const uint64_t received = pcmz_ ? pcmz_->points() : points_;
  if (received != points) {
    return DataLossError(
        fmt::format("{}: received {} points, the summary says {}", server, received, points));
  }
  return pcmz_ ? pcmz_->Commit() : sink_->Commit();
}

}  // namespace pcm::client
