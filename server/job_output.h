// The download half of a Simplify or Refine stream as the job writes it: the output header, then
// the points as chunks or, when the header asked for pcmz_output, as the pieces of a .pcmz
// encoder coding them as `pcm simplify|refine OUT.pcmz` would.
#pragma once

#include <optional>

#include "core/base/status.h"
#include "core/io/pcmz_file.h"
#include "core/pipeline/job.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::server {

// Where a job's responses go: the reactor's write queue.
class ResponseWriter {
 public:
  virtual ~ResponseWriter() = default;
  // Queues `message`, blocking while the queue is full (so a slow client makes the job wait).
  // False when the call has ended.
  virtual bool SendOutput(v1::JobResponse message) = 0;
  // Why SendOutput failed: how the call ended.
  virtual Status Stopped() const = 0;
};

// The job's sink factory: sends the output header, then opens a sink that sends the points
// (positions, normals, feature tags) as chunks of wire::kChunkPoints, or, with `pcmz`, as .pcmz
// pieces coded with PcmzWriteOptionsFor(*pcmz, ...): the bytes the local writer gives. Its
// Commit sends the end frame; the client commits on the summary. INVALID_ARGUMENT for a header
// comment .pcmz cannot hold; RESOURCE_EXHAUSTED for a block coded over the message limit.
SinkFactory OpenResponseSink(ResponseWriter& writer, std::optional<PcmzCoding> pcmz);

}  // namespace pcm::server
