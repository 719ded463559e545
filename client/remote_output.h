// The answer of a Simplify or Refine call as it arrives on the client (client/remote.h
// RemoteOutput): the output header opens the output, each chunk or .pcmz piece is written as it
// comes, and Commit makes the output appear once the call has ended OK.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "client/remote.h"
#include "core/base/status.h"
#include "core/io/pcmz_file.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::client {

class OutputReceiver {
 public:
  // `output` must outlive this.
  explicit OutputReceiver(const RemoteOutput& output) : output_(output) {}

  // Takes an output header, chunk or .pcmz piece; other messages are ignored. INTERNAL for output
  // before the header or a second header, or output of the kind not asked for; the sink's or
  // the file's errors (a piece that is not a whole frame, or whose CRC fails: INVALID_ARGUMENT).
  Status Take(const v1::JobResponse& response);

  // REQUIRES: the call ended OK with a summary counting `points`. INTERNAL when no output header
  // came, DATA_LOSS when the points received are not `points`; then the sink's or file's Commit.
  Status Commit(uint64_t points, const std::string& server);

 private:
  Status Open(const v1::OutputHeader& header);
  Status TakeChunk(const v1::PointChunk& chunk);
  Status TakePiece(const std::string& piece);

  const RemoteOutput& output_;
  bool opened_ = false;
  std::unique_ptr<PointSink> sink_;        // for chunks
  std::unique_ptr<PcmzFrameWriter> pcmz_;  // for .pcmz pieces
  uint64_t chunks_ = 0, points_ = 0;
};

}  // namespace pcm::client
