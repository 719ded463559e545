// A PointSource over the upload half of a job stream: each Next() pulls the next message from
// the client, so gRPC's flow control makes a fast client wait for a slow job instead of the
// server buffering the cloud.
#pragma once

#include <cstdint>
#include <optional>

#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::server {

// The upload stream, one message at a time.
class RequestReader {
 public:
  virtual ~RequestReader() = default;
  // Blocks until the next message arrives: true and `request` filled, or false when the client
  // half-closed. CANCELLED (or DEADLINE_EXCEEDED) when the call ended.
  virtual Result<bool> Read(v1::JobRequest* request) = 0;
};

struct StreamSourceOptions {
  CloudInfo info;                          // format and point count from the header
  Attributes declared;                     // planes every chunk carries (from the header)
  std::optional<uint64_t> declared_count;  // exact count the header promised, if any
  uint64_t max_points = 0;                 // --max-points-per-job; 0 = no limit
};

// Reads chunks after the header until the end marker. Next() returns INVALID_ARGUMENT for a
// second header, a malformed chunk (wire::DecodeChunk), more or fewer points than declared, and
// input that ends without the end marker; RESOURCE_EXHAUSTED past max_points. Errors and the end
// are sticky. info().attributes are the planes delivered (declared ∩ options.info.attributes).
class StreamSource final : public PointSource {
 public:
  StreamSource(RequestReader& reader, StreamSourceOptions options);

  const CloudInfo& info() const override { return options_.info; }
  Result<PointBatch> Next() override;

  uint64_t points_read() const { return points_; }

 private:
  Result<PointBatch> NextUnchecked();

  RequestReader& reader_;
  StreamSourceOptions options_;
  uint64_t chunks_ = 0;
  uint64_t points_ = 0;
  bool ended_ = false;
  Status error_;
};

}  // namespace pcm::server
