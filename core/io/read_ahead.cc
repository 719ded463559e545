#include "core/io/read_ahead.h"

#include <algorithm>
#include <utility>

namespace pcm {

ReadAhead::ReadAhead(PointSource& source, size_t depth)
    : source_(source),
      depth_(std::max<size_t>(depth, 1)),
      info_(source.info()),
      reader_([this] { ReadOn(); }) {}

ReadAhead::~ReadAhead() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

void ReadAhead::ReadOn() {
  while (true) {
    Result<PointBatch> chunk = source_.Next();
    const bool last = !chunk.ok() || chunk->empty();
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return stopping_ || ahead_.size() < depth_; });
    if (stopping_) return;
    ahead_.push_back(Ahead{std::move(chunk), source_.info()});
    lock.unlock();
    changed_.notify_all();
    if (last) return;
  }
}

Result<PointBatch> ReadAhead::Next() {
  if (ended_) return PointBatch(info_.attributes);
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ahead_.empty(); });
  Ahead next = std::move(ahead_.front());
  ahead_.pop_front();
  lock.unlock();
  changed_.notify_all();
  info_ = std::move(next.info);
  ended_ = !next.chunk.ok() || next.chunk->empty();
  return std::move(next.chunk);
}

}  // namespace pcm
