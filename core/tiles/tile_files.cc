#include "core/tiles/tile_files.h"

#include <algorithm>
#include <cassert>
#include <string>

#include <tbb/parallel_for.h>

#include "core/tiles/tile_records.h"

namespace pcm {

TileFiles::TileFiles(TileStorage& storage, std::filesystem::path dir, size_t tiles,
                     Attributes attributes, size_t buffer_bytes)
    : storage_(storage),
      dir_(std::move(dir)),
      attributes_(attributes),
      record_bytes_(tiles_internal::RecordBytes(attributes)),
      buffer_records_(std::max<size_t>(1, buffer_bytes / record_bytes_)),
      buffers_(tiles),
      counts_(tiles, 0),
      flushed_bytes_(tiles, 0) {}

TileFiles::~TileFiles() {
  for (size_t t = 0; t < buffers_.size(); ++t) {
    if (flushed_bytes_[t] > 0) storage_.Remove(PathOf(t));
  }
}

std::filesystem::path TileFiles::PathOf(size_t tile) const {
  return dir_ / ("tile-" + std::to_string(tile) + ".pts");
}

Status TileFiles::Add(const PointBatch& chunk, std::span<const int64_t> tile_of) {
  if (!error_.ok()) return error_;
  const size_t n = chunk.size();
  const size_t tiles = buffers_.size();
  // Blocks of the chunk are encoded in parallel, each point at its place in its tile's order:
  // per block and tile, the count, then where the block's records of the tile start.
  constexpr size_t kBlock = 8192;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<uint64_t> start(blocks * tiles, 0);
  tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      assert(tile_of[i] >= 0 && size_t(tile_of[i]) < tiles);
      ++start[b * tiles + size_t(tile_of[i])];
    }
  });
  for (size_t t = 0; t < tiles; ++t) {
    std::vector<uint8_t>& buffer = buffers_[t];
    uint64_t at = buffer.size();
    for (size_t b = 0; b < blocks; ++b) {
      const uint64_t count = start[b * tiles + t];
      start[b * tiles + t] = at;
      at += count * record_bytes_;
    }
    counts_[t] += (at - buffer.size()) / record_bytes_;
    // Exactly: a doubling vector would hold up to twice the buffers' bytes.
    if (buffer.capacity() < at)
      buffer.reserve(std::max<size_t>(at, buffer_records_ * record_bytes_));
    buffer.resize(at);
  }
  tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
    uint64_t* at = start.data() + b * tiles;
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const auto t = size_t(tile_of[i]);
      tiles_internal::EncodeRecord(chunk, i, attributes_, buffers_[t].data() + at[t]);
      at[t] += record_bytes_;
    }
  });
  const size_t threshold = buffer_records_ * record_bytes_;
  for (size_t t = 0; t < tiles; ++t) {
    if (buffers_[t].size() < threshold) continue;
    PCM_RETURN_IF_ERROR(FlushTile(t));
    // A chunk's share beyond the buffer is not kept: the buffers stay within their bytes.
    if (buffers_[t].capacity() > threshold) std::vector<uint8_t>().swap(buffers_[t]);
  }
  return Status::Ok();
}

Status TileFiles::FlushTile(size_t tile) {
  std::vector<uint8_t>& buffer = buffers_[tile];
  if (buffer.empty()) return Status::Ok();
  // Counted before the write: a write that fails part way may have left bytes to remove.
  flushed_bytes_[tile] += buffer.size();
  bytes_on_disk_ += buffer.size();
  peak_bytes_on_disk_ = std::max(peak_bytes_on_disk_, bytes_on_disk_);
  const Status status = storage_.Append(PathOf(tile), buffer);
  buffer.clear();
  if (!status.ok()) error_ = status;
  return status;
}

Status TileFiles::Flush() {
  if (!error_.ok()) return error_;
  for (size_t t = 0; t < buffers_.size(); ++t) PCM_RETURN_IF_ERROR(FlushTile(t));
  return Status::Ok();
}

Result<PointBatch> TileFiles::Read(size_t tile) const {
  if (!error_.ok()) return error_;
  if (!buffers_[tile].empty()) {
    return FailedPreconditionError(PathOf(tile).string() + ": " +
                                   std::to_string(buffers_[tile].size() / record_bytes_) +
                                   " points are still buffered: Flush() before reading");
  }
  PCM_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, storage_.Read(PathOf(tile)));
  if (bytes.size() != counts_[tile] * record_bytes_) {
    return DataLossError(PathOf(tile).string() + ": holds " + std::to_string(bytes.size()) +
                         " bytes, expected " + std::to_string(counts_[tile] * record_bytes_) +
                         " (" + std::to_string(counts_[tile]) + " points)");
  }
  PointBatch points(attributes_);
  tiles_internal::DecodeRecords(bytes, attributes_, points);
  return points;
}

void TileFiles::Release(size_t tile) {
  if (flushed_bytes_[tile] == 0) return;
  storage_.Remove(PathOf(tile));
  bytes_on_disk_ -= flushed_bytes_[tile];
  flushed_bytes_[tile] = 0;
}

}  // namespace pcm
