// What joins the engine's passes: SimplifyTiled reading a TileSet, and keeping its tiles between
// passes as files in the job's directory. Private to core/pipeline.
#pragma once

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <unordered_map>

#include "core/simplify/simplify.h"
#include "core/tiles/tile_set.h"
#include "core/tiles/tile_storage.h"

namespace pcm::pipeline_internal {

// A TileSet's tiles for SimplifyTiled; each tile's file is released once read.
class TileSetTiles final : public SimplifyTiles {
 public:
  explicit TileSetTiles(TileSet& set) : set_(set) {}
  const Cube& root() const override { return set_.root(); }
  size_t tiles() const override { return set_.tiles(); }
  NodeKey key(size_t tile) const override { return set_.plan().tiles[tile].key; }
  uint64_t points(size_t tile) const override { return set_.plan().tiles[tile].points; }
  Result<PointBatch> Read(size_t tile) override;

 private:
  TileSet& set_;
  std::mutex mutex_;  // TileSet's Read and Release are not thread-safe
};

// Blobs as files "<tile>.<name>" in `dir`, through `storage`; counts the bytes they hold.
class FileScratch final : public TileScratch {
 public:
  FileScratch(TileStorage& storage, std::filesystem::path dir)
      : storage_(storage), dir_(std::move(dir)) {}
  using TileScratch::Write;
  Status Write(size_t tile, const char* name,
               std::span<const std::span<const uint8_t>> pieces) override;
  Result<std::vector<uint8_t>> Read(size_t tile, const char* name, uint64_t offset,
                                    uint64_t bytes) const override;
  Status ReadInto(size_t tile, const char* name, uint64_t offset,
                  std::span<uint8_t> into) const override;
  void Remove(size_t tile, const char* name) override;

  // The most the files held at once, in bytes (sizes as written; replaced blobs counted anew).
  uint64_t peak_bytes() const { return peak_.load(); }

 private:
  std::filesystem::path PathOf(size_t tile, const char* name) const;

  TileStorage& storage_;
  std::filesystem::path dir_;
  std::mutex mutex_;
  std::unordered_map<std::string, uint64_t> sizes_;  // by file name, under mutex_
  std::atomic<uint64_t> held_{0};
  std::atomic<uint64_t> peak_{0};
};

}  // namespace pcm::pipeline_internal
