#include "core/tiles/spill_file.h"

#include <algorithm>
#include <cassert>
#include <string>
#include <utility>

#include "core/tiles/tile_records.h"

namespace pcm {
namespace {

constexpr size_t kSpillBufferBytes = size_t{4} << 20;

class SpillSource final : public PointSource {
 public:
  SpillSource(std::vector<const SpillFile*> runs, CloudInfo info, size_t chunk_points)
      : runs_(std::move(runs)),
        info_(std::move(info)),
        chunk_points_(std::max<size_t>(1, chunk_points)) {
    uint64_t points = 0;
    for (const SpillFile* run : runs_) points += run->points();
    info_.point_count = points;
    if (!runs_.empty()) info_.attributes = runs_.front()->attributes();
  }
  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() override {
    while (run_ < runs_.size() && next_ >= runs_[run_]->points()) ++run_, next_ = 0;
    PointBatch chunk(info_.attributes);
    if (run_ == runs_.size()) return chunk;
    const SpillFile& run = *runs_[run_];
    const size_t n = static_cast<size_t>(std::min<uint64_t>(chunk_points_, run.points() - next_));
    PCM_RETURN_IF_ERROR(run.ReadBack(next_, n, chunk, staging_));
    next_ += n;
    return chunk;
  }

 private:
  std::vector<const SpillFile*> runs_;
  CloudInfo info_;
  size_t chunk_points_;
  size_t run_ = 0;
  uint64_t next_ = 0;
  std::vector<uint8_t> staging_;
};

}  // namespace

SpillFile::SpillFile(TileStorage& storage, std::filesystem::path path, Attributes attributes)
    : storage_(storage),
      path_(std::move(path)),
      attributes_(attributes),
      record_bytes_(tiles_internal::RecordBytes(attributes)),
      buffer_records_(std::max<size_t>(1, kSpillBufferBytes / record_bytes_)) {
  storage_.Remove(path_);
  buffer_.reserve(buffer_records_ * record_bytes_);
}

Status SpillFile::Add(const PointBatch& chunk, size_t begin, size_t end) {
  assert(begin <= end && end <= chunk.size());
  const size_t n = end - begin;
  while (begin < end) {
    const size_t room = buffer_records_ - buffer_.size() / record_bytes_;
    const size_t last = std::min(end, begin + room);
    tiles_internal::EncodeRecords(chunk, begin, last, attributes_, buffer_);
    begin = last;
    if (buffer_.size() >= buffer_records_ * record_bytes_) PCM_RETURN_IF_ERROR(WriteBuffer());
  }
  points_ += n;
  return Status::Ok();
}

Status SpillFile::Finish() {
  PCM_RETURN_IF_ERROR(WriteBuffer());
  std::vector<uint8_t>().swap(buffer_);
  return Status::Ok();
}

Status SpillFile::ReadBack(uint64_t first, size_t n, PointBatch& points,
                           std::vector<uint8_t>& staging) const {
  const uint64_t offset = first * record_bytes_;
  std::span<uint8_t> into;
  const bool positions_only = !attributes_.normals && !attributes_.features;
  if (positions_only) {  // a record is a position as it lies in memory
    points.Clear();
    points.Resize(n);
    const std::span<Vec3f> positions = points.positions();
    into = {reinterpret_cast<uint8_t*>(positions.data()), positions.size_bytes()};
  } else {
    staging.resize(n * record_bytes_);
    into = staging;
  }
  // A short read is DATA_LOSS naming the file, the bytes expected and where.
  PCM_RETURN_IF_ERROR(storage_.ReadInto(path_, offset, into));
  if (!positions_only) tiles_internal::DecodeRecords(staging, attributes_, points);
  return Status::Ok();
}

void SpillFile::Remove() {
  if (!created_) return;
  storage_.Remove(path_);
  created_ = false;
}

Status SpillFile::WriteBuffer() {
  if (buffer_.empty()) return Status::Ok();
  created_ = true;  // before the write: one that fails part way may leave bytes behind
  const Status status = storage_.Append(path_, buffer_);
  buffer_.clear();
  return status;
}

std::unique_ptr<PointSource> ReadSpills(std::vector<const SpillFile*> runs, CloudInfo info,
                                        size_t chunk_points) {
  return std::make_unique<SpillSource>(std::move(runs), std::move(info), chunk_points);
}

}  // namespace pcm
