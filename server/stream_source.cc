#include "server/stream_source.h"

#include <utility>

#include <fmt/format.h>

#include "server/wire.h"

namespace pcm::server {

StreamSource::StreamSource(RequestReader& reader, StreamSourceOptions options)
    : reader_(reader), options_(std::move(options)) {
  options_.info.attributes.normals &= options_.declared.normals;
  options_.info.attributes.features &= options_.declared.features;
}

Result<PointBatch> StreamSource::Next() {
  if (!error_.ok()) return error_;
  if (ended_) return PointBatch(options_.info.attributes);
  Result<PointBatch> next = NextUnchecked();
  if (!next.ok()) error_ = next.status();
  return next;
}

Result<PointBatch> StreamSource::NextUnchecked() {
  v1::JobRequest request;
  while (true) {
    PCM_ASSIGN_OR_RETURN(const bool got, reader_.Read(&request));
    if (!got) {
      return InvalidArgumentError(
          fmt::format("the input stream closed after {} chunks ({} points) without an end marker",
                      chunks_, points_));
    }
    switch (request.kind_case()) {
      case v1::JobRequest::kHeader:
        return InvalidArgumentError(
            fmt::format("a second header after {} chunks: send the header once, first", chunks_));
      case v1::JobRequest::kEnd:
        if (options_.declared_count && points_ != *options_.declared_count) {
          return InvalidArgumentError(
              fmt::format("the header declared {} points, the stream ended after {}",
                          *options_.declared_count, points_));
        }
        if (points_ == 0) return InvalidArgumentError("the input stream holds no points");
        ended_ = true;
        return PointBatch(options_.info.attributes);
      case v1::JobRequest::kChunk: {
        const wire::ChunkPosition position{chunks_, points_};
        PCM_ASSIGN_OR_RETURN(PointBatch batch,
                             wire::DecodeChunk(request.chunk(), options_.declared,
                                               options_.info.attributes, position));
        ++chunks_;
        points_ += batch.size();
        if (options_.declared_count && points_ > *options_.declared_count) {
          return InvalidArgumentError(
              fmt::format("the header declared {} points, chunk {} brings the stream to {}",
                          *options_.declared_count, position.chunk_index, points_));
        }
        if (options_.max_points > 0 && points_ > options_.max_points) {
          return ResourceExhaustedError(
              fmt::format("chunk {} brings the job to {} points, over this server's limit of {} "
                          "(--max-points-per-job)",
                          position.chunk_index, points_, options_.max_points));
        }
        if (!batch.empty()) return batch;
        break;  // an empty chunk: read on
      }
      case v1::JobRequest::KIND_NOT_SET:
        return InvalidArgumentError(fmt::format(
            "message {} of the stream is empty (no header, chunk or end marker)", chunks_ + 1));
    }
  }
}

}  // namespace pcm::server
