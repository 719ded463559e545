// A .pcmz upload as the job reads it: the JobRequest.pcmz pieces after the header, read as one
// byte stream by a PcmzReader a block at a time, each message pulled only when the reader wants
// more bytes (so flow control still makes a fast client wait for a slow job).
#pragma once

#include <memory>

#include "core/base/status.h"
#include "core/codec/pcmz_stream.h"
#include "server/stream_source.h"

namespace pcm::server {

// The job's input as its header says: point chunks (StreamSource), or, with pcmz_input, a .pcmz
// stream whose header is read now (PcmzStreamSource::Open).
Result<std::unique_ptr<UploadSource>> OpenUpload(RequestReader& reader, const v1::JobHeader& header,
                                                 StreamSourceOptions options);

class PcmzStreamSource final : public UploadSource {
 public:
  // Reads the stream's preamble and header frame. info() then has the stream's comments and
  // origin, the planes options.info.attributes ∩ the stream's, options.info.format (empty:
  // "pcmz <version>"), and the declared count or else the stream header's. Errors as Next();
  // also INVALID_ARGUMENT when the stream header's count is not the declared one, and
  // RESOURCE_EXHAUSTED when it is over options.max_points.
  static Result<std::unique_ptr<PcmzStreamSource>> Open(RequestReader& reader,
                                                        StreamSourceOptions options);
  ~PcmzStreamSource() override;

  const CloudInfo& info() const override { return info_; }
  // The next block, then an empty batch once the end frame and the end marker are read.
  // INVALID_ARGUMENT for a point chunk, a second header or an empty message among the pieces, a
  // stream closed without the end marker, and anything the reader refuses (another magic or
  // version, a frame whose CRC fails, a block that does not decode, totals that disagree), the
  // message naming the block or frame and its byte offset; the counts are checked as
  // CloudChunks checks them. Errors and the end are sticky.
  Result<PointBatch> Next() override;
  uint64_t points_read() const override;

 private:
  class Pieces;      // the pieces as one byte stream
  class PieceBytes;  // the reader's view of them
  PcmzStreamSource(std::unique_ptr<Pieces> pieces, std::unique_ptr<codec::PcmzReader> reader,
                   StreamSourceOptions options);
  Result<PointBatch> NextUnchecked();

  std::unique_ptr<Pieces> pieces_;  // what reader_ reads
  std::unique_ptr<codec::PcmzReader> reader_;
  StreamSourceOptions options_;
  CloudInfo info_;
  CloudChunks blocks_;
  bool ended_ = false;
  Status error_;
};

}  // namespace pcm::server
