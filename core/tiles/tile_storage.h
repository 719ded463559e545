// Where the tiled engine keeps its files: append, read back, remove. The local file system in
// production; tests substitute one that fails on demand (a full disk at a chosen byte).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "core/base/status.h"

namespace pcm {

class TileStorage {
 public:
  virtual ~TileStorage() = default;
  // Appends `bytes` to the file at `path`, creating it. Errors name the path: RESOURCE_EXHAUSTED
  // for a full disk or file-size limit, PERMISSION_DENIED, NOT_FOUND for a missing directory.
  virtual Status Append(const std::filesystem::path& path, std::span<const uint8_t> bytes) = 0;
  // The whole file (empty when it does not exist).
  virtual Result<std::vector<uint8_t>> Read(const std::filesystem::path& path) const = 0;
  // Up to `bytes` bytes of the file at `path` from byte `offset`: fewer only where the file ends
  // first (none at or past its end). Unlike Read, a missing file is NOT_FOUND. Errors name the
  // path.
  virtual Result<std::vector<uint8_t>> ReadRange(const std::filesystem::path& path, uint64_t offset,
                                                 size_t bytes) const = 0;
  // Exactly into.size() bytes from byte `offset` into the caller's buffer (DATA_LOSS when the
  // file ends first): for reads repeated into one buffer, which allocate nothing.
  virtual Status ReadInto(const std::filesystem::path& path, uint64_t offset,
                          std::span<uint8_t> into) const;
  // Removes the file; a missing file is not an error.
  virtual void Remove(const std::filesystem::path& path) = 0;
};

// The local file system, through POSIX calls (O_APPEND writes, pread for ranges, EINTR retried).
std::unique_ptr<TileStorage> LocalTileStorage();

}  // namespace pcm
