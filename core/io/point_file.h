// Point cloud files: PLY (ascii, binary little/big endian), XYZ text and OFF, read in chunks and
// written as binary little-endian PLY.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/io/point_stream.h"

namespace pcm {

enum class PointFormat { kAuto, kPly, kXyz, kOff };

struct ReadOptions {
  PointFormat format = PointFormat::kAuto;  // kAuto: by magic ("ply", "OFF"), else by extension
  size_t chunk_points = 64 * 1024;          // points per Next() chunk
  bool read_normals = true;                 // false: skip nx ny nz even when present (saves memory)
};

// Opens `path` for chunked reading. Errors name the file and, for content errors, the line
// (text formats) or byte offset (binary) and what was wrong. INVALID_ARGUMENT for malformed
// content (including zero points, NaN/infinite coordinates, more or fewer points than declared),
// NOT_FOUND for a missing file. Header errors are reported here; body errors by Next().
Result<std::unique_ptr<PointSource>> OpenPointFile(const std::string& path,
                                                   const ReadOptions& options = {});

struct PlyWriteOptions {
  Attributes attributes;              // writes x y z, then nx ny nz and uchar feature when set
  std::vector<std::string> comments;  // header comments, one line each
};

// Opens a sink that writes binary little-endian PLY to `path`. Data goes to a temporary file
// beside `path`, renamed over it on Commit(); without Commit nothing is left behind.
Result<std::unique_ptr<PointSink>> OpenPlyWriter(const std::string& path,
                                                 const PlyWriteOptions& options);

// Reads a whole file into one batch (tests and small clouds).
Result<PointBatch> ReadPointFile(const std::string& path, const ReadOptions& options = {});

// Writes a whole batch as binary PLY with the batch's own attributes.
Status WritePlyFile(const std::string& path, const PointBatch& points,
                    const std::vector<std::string>& comments = {});

}  // namespace pcm
