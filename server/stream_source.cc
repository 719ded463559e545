#include "server/stream_source.h"

#include <string>
#include <utility>

#include <fmt/format.h>

#include "server/wire.h"

namespace pcm::server {
namespace {

StreamSourceOptions Delivering(StreamSourceOptions options) {
  options.info.attributes.normals &= options.declared.normals;
  options.info.attributes.features &= options.declared.features;
  return options;
}

std::string FirstMessageName(const v1::JobRequest& request) {
  switch (request.kind_case()) {
    case v1::JobRequest::kChunk:
      return "a point chunk";
    case v1::JobRequest::kPcmz:
      return "a .pcmz piece";
    case v1::JobRequest::kEnd:
      return "the end marker";
    default:
      return "an empty message";
  }
}

}  // namespace

Result<v1::JobHeader> ReadJobHeader(RequestReader& reader, JobKind kind) {
  v1::JobRequest first;
  PCM_ASSIGN_OR_RETURN(const bool got, reader.Read(&first));
  if (!got) return InvalidArgumentError("the stream closed before its header");
  if (!first.has_header()) {
    return InvalidArgumentError(
        fmt::format("data before the header: the first message is {}; it must be the header",
                    FirstMessageName(first)));
  }
  const bool simplify = kind == JobKind::kSimplify;
  const v1::JobHeader& header = first.header();
  if (header.options_case() == (simplify ? v1::JobHeader::kRefine : v1::JobHeader::kSimplify)) {
    return InvalidArgumentError(simplify ? "header: refine options sent to Simplify"
                                         : "header: simplify options sent to Refine");
  }
  return std::move(*first.mutable_header());
}

Result<StreamSourceOptions> CloudSourceOptions(const v1::CloudHeader& cloud, uint64_t max_points,
                                               std::string_view field) {
  StreamSourceOptions options;
  options.info.format = cloud.format().empty() ? "pcm stream" : cloud.format();
  options.info.comments.assign(cloud.comments().begin(), cloud.comments().end());
  options.info.origin = wire::FromProto(cloud.origin());
  options.declared = wire::FromProto(cloud.attributes());
  options.max_points = max_points;
  if (cloud.has_point_count()) {
    const uint64_t count = cloud.point_count();
    if (count == 0) {
      return InvalidArgumentError(fmt::format("header: {} is 0; a job needs points", field));
    }
    if (max_points > 0 && count > max_points) {
      return ResourceExhaustedError(
          fmt::format("header: {} {} is over this server's limit of {} points a job "
                      "(--max-points-per-job)",
                      field, count, max_points));
    }
    options.declared_count = count;
    if (count <= kMaxReserveHint) options.info.point_count = count;
  }
  return options;
}

CloudChunks::CloudChunks(const StreamSourceOptions& options, uint64_t job_points_before)
    : declared_(options.declared),
      wanted_(options.info.attributes),
      declared_count_(options.declared_count),
      max_points_(options.max_points),
      job_points_before_(job_points_before) {}

Result<PointBatch> CloudChunks::Decode(const v1::PointChunk& chunk) {
  const wire::ChunkPosition position{chunks_, points_};
  PCM_ASSIGN_OR_RETURN(PointBatch batch, wire::DecodeChunk(chunk, declared_, wanted_, position));
  PCM_RETURN_IF_ERROR(Count(batch.size(), fmt::format("chunk {}", position.chunk_index)));
  return batch;
}

Status CloudChunks::Count(uint64_t points, std::string_view what) {
  ++chunks_;
  points_ += points;
  if (declared_count_ && points_ > *declared_count_) {
    return InvalidArgumentError(
        fmt::format("the header declared {} points, {} brings the stream to {}", *declared_count_,
                    what, points_));
  }
  const uint64_t job_points = job_points_before_ + points_;
  if (max_points_ > 0 && job_points > max_points_) {
    return ResourceExhaustedError(
        fmt::format("{} brings the job to {} points, over this server's limit of {} "
                    "(--max-points-per-job)",
                    what, job_points, max_points_));
  }
  return Status::Ok();
}

Status CloudChunks::CheckEnd(std::string_view ended) const {
  if (declared_count_ && points_ != *declared_count_) {
    return InvalidArgumentError(fmt::format("the header declared {} points, {} after {}",
                                            *declared_count_, ended, points_));
  }
  return Status::Ok();
}

StreamSource::StreamSource(RequestReader& reader, StreamSourceOptions options)
    : reader_(reader), options_(Delivering(std::move(options))), chunks_(options_) {}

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
                      chunks_.chunks(), chunks_.points()));
    }
    switch (request.kind_case()) {
      case v1::JobRequest::kHeader:
        return InvalidArgumentError(fmt::format(
            "a second header after {} chunks: send the header once, first", chunks_.chunks()));
      case v1::JobRequest::kEnd:
        PCM_RETURN_IF_ERROR(chunks_.CheckEnd());
        if (chunks_.points() == 0) return InvalidArgumentError("the input stream holds no points");
        ended_ = true;
        return PointBatch(options_.info.attributes);
      case v1::JobRequest::kChunk: {
        PCM_ASSIGN_OR_RETURN(PointBatch batch, chunks_.Decode(request.chunk()));
        if (!batch.empty()) return batch;
        break;  // an empty chunk: read on
      }
      case v1::JobRequest::kPcmz:
        return InvalidArgumentError(
            fmt::format("a .pcmz piece after {} chunks, but the header did not set pcmz_input",
                        chunks_.chunks()));
      case v1::JobRequest::KIND_NOT_SET:
        return InvalidArgumentError(
            fmt::format("message {} of the stream is empty (no header, chunk or end marker)",
                        chunks_.chunks() + 1));
    }
  }
}

}  // namespace pcm::server
