// A run of point records appended through a large buffer and read back in ranges: the tiled
// engine's spill (core/tiles/tile_set.h) and refinement's round outputs. Removed on every path out.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/io/point_stream.h"
#include "core/tiles/tile_storage.h"

namespace pcm {

class SpillFile {
 public:
  // Removes any file at `path` first (a stale run there would be appended to).
  SpillFile(TileStorage& storage, std::filesystem::path path, Attributes attributes);
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;
  ~SpillFile() { Remove(); }

  const std::filesystem::path& path() const { return path_; }
  const Attributes& attributes() const { return attributes_; }
  uint64_t points() const { return points_; }
  uint64_t bytes() const { return points_ * record_bytes_; }

  // Appends the chunk's points. Errors name the file (RESOURCE_EXHAUSTED for a full disk).
  // REQUIRES: chunk carries the attributes.
  Status Add(const PointBatch& chunk) { return Add(chunk, 0, chunk.size()); }
  // Appends the chunk's points [begin, end).
  Status Add(const PointBatch& chunk, size_t begin, size_t end);
  // Writes what the buffer holds; then the run can be read back.
  Status Finish();

  // Replaces `points` with points [first, first + n) of the run: DATA_LOSS naming the file when
  // it holds fewer. Positions alone are read straight into `points`; records with normals or
  // features go through `staging`, a buffer the caller keeps from call to call. REQUIRES:
  // Finish(), `points` carries the attributes.
  Status ReadBack(uint64_t first, size_t n, PointBatch& points,
                  std::vector<uint8_t>& staging) const;

  void Remove();

 private:
  Status WriteBuffer();

  TileStorage& storage_;
  std::filesystem::path path_;
  Attributes attributes_;
  size_t record_bytes_;
  size_t buffer_records_;
  std::vector<uint8_t> buffer_;
  uint64_t points_ = 0;
  bool created_ = false;
};

// The points of finished spill runs, one after the other, in chunks of `chunk_points`: a source
// for the next pass. The runs must outlive it; `info` is what it reports (its point count and
// attributes are set from the runs).
std::unique_ptr<PointSource> ReadSpills(std::vector<const SpillFile*> runs, CloudInfo info,
                                        size_t chunk_points = size_t{1} << 16);

}  // namespace pcm
