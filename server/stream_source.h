// The upload half of a job stream as the job reads it: one message at a time (MessageReader),
// one cloud's chunks decoded and counted (CloudChunks), and a PointSource over a Simplify or
// Refine stream (StreamSource). Each read pulls the next message from the client, so gRPC's flow
// control makes a fast client wait for a slow job instead of the server buffering the cloud.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::server {

// The upload stream, one message at a time.
template <typename Request>
class MessageReader {
 public:
  virtual ~MessageReader() = default;
  // Blocks until the next message arrives: true and `request` filled, or false when the client
  // half-closed. CANCELLED (or DEADLINE_EXCEEDED) when the call ended.
  virtual Result<bool> Read(Request* request) = 0;
};
using RequestReader = MessageReader<v1::JobRequest>;

enum class JobKind { kSimplify, kRefine };

// The first message of a Simplify or Refine stream, which must be the header with options for
// `kind` (or none, for the defaults). INVALID_ARGUMENT when the stream closes first, another
// message comes first, or the options are the other kind's; the reader's errors as they are.
Result<v1::JobHeader> ReadJobHeader(RequestReader& reader, JobKind kind);

struct StreamSourceOptions {
  CloudInfo info;                          // format and point count from the header
  Attributes declared;                     // planes every chunk carries (from the header)
  std::optional<uint64_t> declared_count;  // exact count the header promised, if any
  uint64_t max_points = 0;                 // --max-points-per-job; 0 = no limit
};

// The options for the cloud a CloudHeader describes: its format, comments, planes and declared
// count, and the job's limit. info.attributes are left empty (positions only): the caller adds
// the planes its job uses. `field` names the count in messages ("point_count",
// "original.point_count"). INVALID_ARGUMENT for a declared count of 0, RESOURCE_EXHAUSTED for
// one over `max_points` (when not 0).
Result<StreamSourceOptions> CloudSourceOptions(const v1::CloudHeader& cloud, uint64_t max_points,
                                               std::string_view field = "point_count");

// Declared counts above this are not used to reserve memory up front (a header cannot make the
// server allocate what the stream never sends); the limit check still uses the full count.
inline constexpr uint64_t kMaxReserveHint = uint64_t{1} << 27;

// One cloud's chunks, in order: decodes each (wire::DecodeChunk, naming the chunk) and counts
// them against the declared count and the job's limit.
class CloudChunks {
 public:
  // Batches get the planes options.info.attributes ∩ options.declared. `job_points_before`:
  // points the job holds already (another cloud of the same call), counted against max_points.
  explicit CloudChunks(const StreamSourceOptions& options, uint64_t job_points_before = 0);

  // INVALID_ARGUMENT as wire::DecodeChunk, or when the points pass the declared count;
  // RESOURCE_EXHAUSTED when the job's points pass max_points. An empty chunk gives an empty
  // batch.
  Result<PointBatch> Decode(const v1::PointChunk& chunk);
  // Counts `points` more, which `what` brought ("block 3"), with Decode's checks.
  Status Count(uint64_t points, std::string_view what);
  // At the cloud's end: INVALID_ARGUMENT when fewer points came than declared. `ended` says what
  // ended the cloud, for the message ("the stream ended").
  Status CheckEnd(std::string_view ended = "the stream ended") const;

  uint64_t chunks() const { return chunks_; }
  uint64_t points() const { return points_; }

 private:
  Attributes declared_;
  Attributes wanted_;
  std::optional<uint64_t> declared_count_;
  uint64_t max_points_ = 0;
  uint64_t job_points_before_ = 0;
  uint64_t chunks_ = 0;
  uint64_t points_ = 0;
};

// A job's input as the job reads it: point chunks (StreamSource) or a .pcmz stream
// (server/pcmz_upload.h).
class UploadSource : public PointSource {
 public:
  virtual uint64_t points_read() const = 0;
};

// Reads chunks after the header until the end marker. Next() returns INVALID_ARGUMENT for a
// second header, a malformed chunk (wire::DecodeChunk), more or fewer points than declared, and
// input that ends without the end marker; RESOURCE_EXHAUSTED past max_points. Errors and the end
// are sticky. info().attributes are the planes delivered (declared ∩ options.info.attributes).
class StreamSource final : public UploadSource {
 public:
  StreamSource(RequestReader& reader, StreamSourceOptions options);

  const CloudInfo& info() const override { return options_.info; }
  Result<PointBatch> Next() override;

  uint64_t points_read() const override { return chunks_.points(); }

 private:
  Result<PointBatch> NextUnchecked();

  RequestReader& reader_;
  StreamSourceOptions options_;
  CloudChunks chunks_;
  bool ended_ = false;
  Status error_;
};

}  // namespace pcm::server
