#include "core/pipeline/tile_adapters.h"

#include <algorithm>
#include <string>

namespace pcm::pipeline_internal {

Result<PointBatch> TileSetTiles::Read(size_t tile) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Result<PointBatch> points = set_.Read(tile);
  set_.Release(tile);
  return points;
}

std::filesystem::path FileScratch::PathOf(size_t tile, const char* name) const {
  return dir_ / (std::to_string(tile) + "." + name);
}

Status FileScratch::Write(size_t tile, const char* name,
                          std::span<const std::span<const uint8_t>> pieces) {
  Remove(tile, name);
  const std::filesystem::path path = PathOf(tile, name);
  uint64_t bytes = 0;
  for (const auto& piece : pieces) bytes += piece.size();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    sizes_[path.filename().string()] = bytes;
  }
  const uint64_t held = held_ += bytes;
  uint64_t peak = peak_.load();
  while (held > peak && !peak_.compare_exchange_weak(peak, held)) {
  }
  for (const auto& piece : pieces) PCM_RETURN_IF_ERROR(storage_.Append(path, piece));
  return Status::Ok();
}

Result<std::vector<uint8_t>> FileScratch::Read(size_t tile, const char* name, uint64_t offset,
                                               uint64_t bytes) const {
  const std::filesystem::path path = PathOf(tile, name);
  if (offset == 0 && bytes == ~uint64_t{0}) return storage_.Read(path);
  return storage_.ReadRange(path, offset, static_cast<size_t>(bytes));
}

Status FileScratch::ReadInto(size_t tile, const char* name, uint64_t offset,
                             std::span<uint8_t> into) const {
  return storage_.ReadInto(PathOf(tile, name), offset, into);
}

void FileScratch::Remove(size_t tile, const char* name) {
  const std::filesystem::path path = PathOf(tile, name);
  const std::string file = path.filename().string();
  uint64_t freed = 0;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = sizes_.find(file);
    if (it == sizes_.end()) return;
    freed = it->second;
    sizes_.erase(it);
  }
  held_ -= freed;
  storage_.Remove(path);
}

}  // namespace pcm::pipeline_internal
