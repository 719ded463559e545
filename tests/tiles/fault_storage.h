// A tile storage over the local file system that fails on demand, for the tiles tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <utility>
#include <vector>

#include "core/tiles/tile_storage.h"

namespace pcm::testing {

class FaultyStorage final : public TileStorage {
 public:
  // Like a disk with `capacity` bytes free: the append that crosses it writes what fits (a torn
  // write) and fails with RESOURCE_EXHAUSTED naming the file; later appends write nothing.
  explicit FaultyStorage(uint64_t capacity = std::numeric_limits<uint64_t>::max())
      : capacity_(capacity) {}

  // Ranged reads after the first `reads` fail with `error`.
  void FailRangeReadsAfter(uint64_t reads, Status error) {
    good_reads_ = reads;
    read_error_ = std::move(error);
  }

  // Thread-safe: the engine writes tiles from several threads.
  Status Append(const std::filesystem::path& path, std::span<const uint8_t> bytes) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++appends_;
    if (used_ + bytes.size() > capacity_) {
      const auto fits = static_cast<size_t>(capacity_ - used_);
      if (fits > 0) {
        used_ += fits;
        Status ignored = local_->Append(path, bytes.first(fits));
        (void)ignored;
      }
      return ResourceExhaustedError(path.string() + ": cannot write: No space left on device");
    }
    used_ += bytes.size();
    return local_->Append(path, bytes);
  }
  Result<std::vector<uint8_t>> Read(const std::filesystem::path& path) const override {
    return local_->Read(path);
  }
  Result<std::vector<uint8_t>> ReadRange(const std::filesystem::path& path, uint64_t offset,
                                         size_t bytes) const override {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (range_reads_++ >= good_reads_) return read_error_;
    }
    return local_->ReadRange(path, offset, bytes);
  }
  void Remove(const std::filesystem::path& path) override { local_->Remove(path); }

  uint64_t appends() const { return appends_; }
  uint64_t bytes_appended() const { return used_; }
  uint64_t range_reads() const { return range_reads_; }

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<TileStorage> local_ = LocalTileStorage();
  uint64_t capacity_;
  uint64_t used_ = 0;
  uint64_t appends_ = 0;
  mutable uint64_t range_reads_ = 0;
  uint64_t good_reads_ = std::numeric_limits<uint64_t>::max();
  Status read_error_;
};

}  // namespace pcm::testing
