// Private to core/io: the point sources behind OpenPointFile, one per format. Each takes an
// opened file positioned at its first byte.
#pragma once

#include <memory>
#include <optional>

#include "core/base/status.h"
#include "core/io/file_reader.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_file.h"
#include "core/io/point_stream.h"

namespace pcm::io_internal {

// Base of the file sources: Next() delegates to NextChunk() and remembers the first error, so a
// failed source stays failed. Subclasses fill info_.
class ChunkedSource : public PointSource {
 public:
  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() final {
    if (error_.has_value()) return *error_;
    Result<PointBatch> chunk = NextChunk();
    if (!chunk.ok()) error_ = chunk.status();
    return chunk;
  }

 protected:
  virtual Result<PointBatch> NextChunk() = 0;
  CloudInfo info_;

 private:
  std::optional<Status> error_;
};

Result<std::unique_ptr<PointSource>> OpenPlySource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);
Result<std::unique_ptr<PointSource>> OpenXyzSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);
Result<std::unique_ptr<PointSource>> OpenOffSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);
// Blocks are the chunks: options.chunk_points does not apply.
Result<std::unique_ptr<PcmzFileSource>> OpenPcmzSource(std::unique_ptr<FileReader> file,
                                                       const ReadOptions& options);

}  // namespace pcm::io_internal
