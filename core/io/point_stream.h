// The chunked source and sink every job reads from and writes to: files, samplers, gRPC streams.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"

namespace pcm {

// What a source knows about its cloud before the first chunk.
struct CloudInfo {
  std::string format;                   // e.g. "ply binary_little_endian", "xyz", "off"
  Attributes attributes;                // what Next() delivers (after ReadOptions are applied)
  std::optional<uint64_t> point_count;  // declared count, when the format has one
  std::vector<std::string> comments;    // PLY header comments, without the "comment " prefix
  // Positions are offsets from this (core/io/origin.h): zero unless the coordinates are large.
  // File readers fix it when they read the first point, so it is final after the first Next().
  Vec3d origin = Vec3d::Zero();
};

class PointSource {
 public:
  virtual ~PointSource() = default;
  virtual const CloudInfo& info() const = 0;
  // The next chunk of points, or an empty batch at the end of the input. After an error, the
  // source is finished. Not thread-safe.
  virtual Result<PointBatch> Next() = 0;
};

class PointSink {
 public:
  virtual ~PointSink() = default;
  // REQUIRES: chunk carries at least the attributes the sink was opened with.
  virtual Status Write(const PointBatch& chunk) = 0;
  // Makes the output visible (a file appears under its final name only now). A sink destroyed
  // without a successful Commit leaves nothing behind.
  virtual Status Commit() = 0;
};

}  // namespace pcm
