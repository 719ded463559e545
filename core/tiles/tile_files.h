// The tiled engine's distribute pass (PotreeConverter 2's "distribute to chunk files"): points go
// to their tile's file through a small buffer a tile, and each tile is read back whole when it is
// processed. Records are the points' planes in order: x y z float32, then nx ny nz float32 and a
// feature byte when the attributes have them, little-endian as in memory (core/tiles/
// tile_records.h, shared with the spill).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/tiles/tile_storage.h"

namespace pcm {

class TileFiles {
 public:
  // Files "tile-<index>.pts" in `dir` (which must exist), one a tile; `buffer_bytes` of buffer a
  // tile (at least one record). The files are removed when this object is destroyed, whatever
  // happened: a failed or cancelled job leaves nothing.
  TileFiles(TileStorage& storage, std::filesystem::path dir, size_t tiles, Attributes attributes,
            size_t buffer_bytes);
  TileFiles(const TileFiles&) = delete;
  TileFiles& operator=(const TileFiles&) = delete;
  ~TileFiles();

  size_t tiles() const { return buffers_.size(); }
  const Attributes& attributes() const { return attributes_; }

  // Appends every point of `chunk` (which carries attributes()), point i to tile tile_of[i], each
  // tile's in order; encoded on all threads. After an error (RESOURCE_EXHAUSTED on a full disk,
  // naming the file), every call returns it. REQUIRES: every tile_of[i] is a tile.
  Status Add(const PointBatch& chunk, std::span<const int64_t> tile_of);
  // Writes what the buffers hold. Then tiles can be read.
  Status Flush();
  // The points of one tile, in the order they were added. REQUIRES: Flush() since the last Add.
  Result<PointBatch> Read(size_t tile) const;
  // Removes one tile's file, once it has been processed.
  void Release(size_t tile);

  uint64_t points(size_t tile) const { return counts_[tile]; }
  // Bytes written to files so far, and the most the files have held at once.
  uint64_t bytes_on_disk() const { return bytes_on_disk_; }
  uint64_t peak_bytes_on_disk() const { return peak_bytes_on_disk_; }

 private:
  std::filesystem::path PathOf(size_t tile) const;
  Status FlushTile(size_t tile);

  TileStorage& storage_;
  std::filesystem::path dir_;
  Attributes attributes_;
  size_t record_bytes_ = 0;
  size_t buffer_records_ = 0;
  std::vector<std::vector<uint8_t>> buffers_;
  std::vector<uint64_t> counts_;
  std::vector<uint64_t> flushed_bytes_;  // per tile, on disk
  uint64_t bytes_on_disk_ = 0;
  uint64_t peak_bytes_on_disk_ = 0;
  Status error_;
};

}  // namespace pcm
