// What the tiled passes (simplify, refine) read and where they keep tiles between passes; the
// engine (core/pipeline) provides them over a TileSet and the job's directory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/octree/node_key.h"
#include "core/octree/octree.h"

namespace pcm {

// A cloud cut into tiles: nodes of one octree over root(), in Morton order, holding every point
// once.
class CloudTiles {
 public:
  virtual ~CloudTiles() = default;
  virtual const Cube& root() const = 0;
  virtual size_t tiles() const = 0;
  virtual NodeKey key(size_t tile) const = 0;
  virtual uint64_t points(size_t tile) const = 0;
  // The tile's points, positions at least, in any order. Called once a tile, from any thread;
  // thread-safe for distinct tiles.
  virtual Result<PointBatch> Read(size_t tile) = 0;
};

// Where a tiled pass keeps each tile between passes, so that only the tiles in flight are in
// memory: named byte blobs per tile (the tiled engine's work directory).
class TileScratch {
 public:
  virtual ~TileScratch() = default;
  // Replaces blob `name` of `tile` with the pieces, one after the other. Errors name the file
  // (RESOURCE_EXHAUSTED for a full disk).
  virtual Status Write(size_t tile, const char* name,
                       std::span<const std::span<const uint8_t>> pieces) = 0;
  Status Write(size_t tile, const char* name, std::span<const uint8_t> bytes) {
    const std::span<const uint8_t> one[] = {bytes};
    return Write(tile, name, one);
  }
  // Up to `bytes` bytes of the blob from `offset` (fewer at its end; all of it for ~0).
  virtual Result<std::vector<uint8_t>> Read(size_t tile, const char* name, uint64_t offset,
                                            uint64_t bytes) const = 0;
  // Exactly into.size() bytes of the blob from `offset` into the caller's buffer (DATA_LOSS when
  // the blob ends first), for passes that read every tile again into one buffer.
  virtual Status ReadInto(size_t tile, const char* name, uint64_t offset,
                          std::span<uint8_t> into) const = 0;
  virtual void Remove(size_t tile, const char* name) = 0;
};

}  // namespace pcm
