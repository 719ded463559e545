// The upload half of a call, on the client: a Simplify or Refine job's cloud as float chunks, coded
// as .pcmz, or a .pcmz file's bytes as they are (RemoteInput); and what Compare's upload shares
// with it (cloud headers, chunked sending, files read in pieces).
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "client/remote.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "pcm/v1/point_cloud.pb.h"
#include "server/wire.h"

namespace pcm::client {

// Sends one request; false once the call has ended (stop sending: the call's status says why).
using WriteRequest = std::function<bool(const v1::JobRequest&)>;

// A job's cloud, ready to go up after the header.
class Upload {
 public:
  virtual ~Upload() = default;
  // Fills what the job's header says of the cloud: `cloud`, and pcmz_input.
  virtual void DescribeIn(v1::JobHeader* header) const = 0;
  // Sends the cloud: true when all of it went, false when a write failed. Errors: the source's
  // or the file's.
  virtual Result<bool> Send(const WriteRequest& write) = 0;
};

// Opens `input` for upload, with every plane its source has (`with_planes`) or positions only.
// Reads the source's first chunk, so that the header carries the origin it fixes. Errors: the
// source's, the .pcmz file's (NOT_FOUND naming it), INVALID_ARGUMENT for an upload precision that
// is not a positive number.
Result<std::unique_ptr<Upload>> OpenUpload(const RemoteInput& input, bool with_planes);

// The header of `source`'s cloud, sent with the planes `attributes`.
v1::CloudHeader CloudHeaderOf(const PointSource& source, const Attributes& attributes);

// Hands every chunk of `source`, in runs of at most wire::kChunkPoints points, to
// `send(batch, begin, end)`. False as soon as a send fails (the call has ended).
template <typename Send>
Result<bool> SendCloud(PointSource& source, Send send) {
  while (true) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source.Next());
    if (chunk.empty()) return true;
    for (size_t begin = 0; begin < chunk.size(); begin += wire::kChunkPoints) {
      if (!send(chunk, begin, std::min(chunk.size(), begin + wire::kChunkPoints))) return false;
    }
  }
}

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using UniqueFile = std::unique_ptr<std::FILE, FileCloser>;

// `path` opened for reading; the error names it and `what` it is ("the mesh").
Result<UniqueFile> OpenForReading(const std::string& path, const std::string& what);
// The next `size` bytes of `file` (fewer at its end, none after it).
Result<std::string> ReadPiece(std::FILE* file, const std::string& path, size_t size);

}  // namespace pcm::client
