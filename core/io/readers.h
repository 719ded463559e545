// Private to core/io: the point sources behind OpenPointFile, one per format. Each takes an
// opened file positioned at its first byte.
#pragma once

#include <memory>

#include "core/base/status.h"
#include "core/io/file_reader.h"
#include "core/io/point_file.h"
#include "core/io/point_stream.h"

namespace pcm::io_internal {

Result<std::unique_ptr<PointSource>> OpenPlySource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);
Result<std::unique_ptr<PointSource>> OpenXyzSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);
Result<std::unique_ptr<PointSource>> OpenOffSource(std::unique_ptr<FileReader> file,
                                                   const ReadOptions& options);

}  // namespace pcm::io_internal
