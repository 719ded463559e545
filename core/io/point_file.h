// Point cloud files: PLY (ascii, binary little/big endian), XYZ text, OFF and .pcmz (pcm's
// bitstream, core/io/pcmz_file.h), read in chunks; written as binary little-endian PLY or .pcmz.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/io/point_stream.h"

namespace pcm {

enum class PointFormat { kAuto, kPly, kXyz, kOff, kPcmz };

struct ReadOptions {
  PointFormat format = PointFormat::kAuto;  // kAuto: by magic ("ply", "OFF", "PCMZ"), else by
                                            // extension
  size_t chunk_points = 64 * 1024;          // points per Next() chunk
  bool read_normals = true;                 // false: skip nx ny nz even when present (saves memory)
};

// Opens `path` for chunked reading. Errors name the file and, for content errors, the line
// (text formats) or byte offset (binary) and what was wrong. INVALID_ARGUMENT for malformed
// content (including zero points, NaN/infinite coordinates, more or fewer points than declared),
// NOT_FOUND for a missing file. Header errors are reported here; body errors by Next(), and a
// source that failed returns the same error from every later Next().
//
// What is read: PLY `vertex` x y z (any scalar type), nx ny nz when all three exist, `feature`
// (0 flat, 1 crease, 2 corner) as Feature tags; other properties and elements are skipped, and
// ascii PLY has one record per line (blank lines allowed). XYZ: 3 or 6 columns, fixed by the
// first data line. OFF: the vertices of an "OFF" file, or with normals of an "NOFF" file.
// Trailing data is detected only when `vertex` is the last element (OFF: when there are no
// faces). .pcmz: a block a chunk, whatever chunk_points says. The file is read through a 1 MiB
// buffer, never whole; chunk_points 0 counts as 1.
Result<std::unique_ptr<PointSource>> OpenPointFile(const std::string& path,
                                                   const ReadOptions& options = {});

struct PlyWriteOptions {
  Attributes attributes;              // writes x y z, then nx ny nz and uchar feature when set
  std::vector<std::string> comments;  // header comments, one line each
  // Added to every position, which is then written as double x y z (core/io/origin.h); the zero
  // origin writes float x y z.
  Vec3d origin = Vec3d::Zero();
};

// Opens a sink that writes binary little-endian PLY to `path`. Data goes to a temporary file
// beside `path` ("<path>.tmp-<host>-<pid>-XXXXXX", mode 0644), renamed over it on Commit();
// without Commit nothing is left behind, and those that killed runs left are removed first. The
// output is deterministic: the same points give the same bytes, however they are chunked.
//
// The header ends with a padding comment ("comment pcm-padding...") whose length makes room for
// any vertex count, so Commit() rewrites the header in place; readers here drop that comment.
// Errors: a comment with a line break (INVALID_ARGUMENT, here); a chunk lacking the attributes
// (FAILED_PRECONDITION) or with a non-finite coordinate (INVALID_ARGUMENT, nothing of that
// chunk is written); write failures name the path and strerror, RESOURCE_EXHAUSTED for a full
// disk or file-size limit. After a write failure every call returns it; Write or Commit after
// Commit is FAILED_PRECONDITION.
Result<std::unique_ptr<PointSink>> OpenPlyWriter(const std::string& path,
                                                 const PlyWriteOptions& options);

// Whether an output may be written at `path`, for a caller to ask before a job starts (the
// writers ask again when they open it, and before the final rename): OK when nothing is there
// yet, a regular file, or a symbolic link to a regular file (written through: the target is
// replaced, the link kept). INVALID_ARGUMENT naming the path when a directory, a device (such as
// /dev/null), a FIFO, a socket, or a link to one of those or to nothing is there, which the
// output would otherwise replace. Does not check that the directory is writable.
Status CheckOutputFile(const std::string& path);

// Reads what is left of `source` into one batch, with the source's attributes.
Result<PointBatch> ReadRest(PointSource& source);

// Reads a whole file into one batch (tests and small clouds). Positions are offsets from the
// file's origin (core/io/origin.h), stored in *origin when given; without `origin`, a file
// whose origin is not zero is FAILED_PRECONDITION rather than a silently shifted cloud.
Result<PointBatch> ReadPointFile(const std::string& path, const ReadOptions& options = {},
                                 Vec3d* origin = nullptr);

// Writes a whole batch as binary PLY with the batch's own attributes.
Status WritePlyFile(const std::string& path, const PointBatch& points,
                    const std::vector<std::string>& comments = {},
                    const Vec3d& origin = Vec3d::Zero());

}  // namespace pcm
