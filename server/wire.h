// Proto <-> core conversions of the wire contract (proto/pcm/v1/point_cloud.proto), shared by the
// server and the remote client so both sides read and write the same bytes.
#pragma once

#include <cstdint>

#include <grpcpp/support/status.h>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::wire {

// Both ends keep every message under this size and set it as their receive limit explicitly
// (it is gRPC's default). A chunk of kChunkPoints points with normals and features is 1.6 MiB.
inline constexpr int kMaxMessageBytes = 4 * 1024 * 1024;
inline constexpr size_t kChunkPoints = 64 * 1024;
// HTTP/2 flow-control window of a stream, both ways: a few chunks may be in flight, no more.
// gRPC's default (64 KiB, grown by BDP probes) throttles 768 KiB messages to tens of MB/s.
inline constexpr int kStreamWindowBytes = 4 * 1024 * 1024;
// HTTP/2 frames of up to 1 MiB (default 16 KiB): fewer frames a chunk.
inline constexpr int kMaxFrameBytes = 1024 * 1024;
// Bytes per point of each PointChunk plane.
inline constexpr size_t kPositionStride = 12;
inline constexpr size_t kNormalStride = 12;
inline constexpr size_t kFeatureStride = 1;

// The mapping is one to one: core codes are numbered like gRPC's.
grpc::Status ToGrpcStatus(const Status& status);
Status FromGrpcStatus(const grpc::Status& status);

v1::Attributes ToProto(const Attributes& attributes);
Attributes FromProto(const v1::Attributes& attributes);
v1::Vec3d ToProto(const Vec3d& v);
Vec3d FromProto(const v1::Vec3d& v);

// Points [begin, end) of `points` into `chunk`, with the planes `attributes` names.
// REQUIRES: begin <= end <= points.size(), points carries `attributes`.
void EncodeChunk(const PointBatch& points, size_t begin, size_t end, const Attributes& attributes,
                 v1::PointChunk* chunk);

// Where a chunk sits in its stream, for error messages.
struct ChunkPosition {
  uint64_t chunk_index = 0;  // 0-based count of chunks before this one
  uint64_t first_point = 0;  // points before this chunk
};

// Decodes a chunk that must carry the planes `declared` names; the batch gets the attributes
// `wanted` (a subset of `declared`; other planes are checked, then dropped). INVALID_ARGUMENT
// naming the chunk, the plane and the byte length for a length that is not a multiple of the
// stride or planes that disagree on the point count, a plane present that was not declared, a
// feature tag above 2, and a NaN or infinite coordinate (naming the point and the axis).
Result<PointBatch> DecodeChunk(const v1::PointChunk& chunk, const Attributes& declared,
                               const Attributes& wanted, const ChunkPosition& position);

// The options of a Simplify header, unset fields taking core defaults; then validated
// (INVALID_ARGUMENT naming the field).
Result<SimplifyOptions> FromProto(const v1::SimplifyOptions& options);
// Every field set, so the server runs exactly the client's options.
v1::SimplifyOptions ToProto(const SimplifyOptions& options);

v1::SimplifySummary ToProto(const SimplifyJobSummary& summary);
SimplifyJobSummary FromProto(const v1::SimplifySummary& summary);

// Refine options likewise (unset fields: core defaults), validated.
Result<RefineOptions> FromProto(const v1::RefineOptions& options);
v1::RefineOptions ToProto(const RefineOptions& options);

v1::RefineSummary ToProto(const RefineJobSummary& summary);
RefineJobSummary FromProto(const v1::RefineSummary& summary);

v1::Progress ToProto(const Progress& progress);
Progress FromProto(const v1::Progress& progress);

}  // namespace pcm::wire
