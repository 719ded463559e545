// A source read on a thread of its own, a few chunks ahead of its consumer, so that parsing the
// input overlaps with what the consumer does with each chunk (the tiled engine's spill writes it
// to disk, its fast path copies it into one batch).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <thread>

#include "core/io/point_stream.h"

namespace pcm {

class ReadAhead final : public PointSource {
 public:
  // Starts reading `source`, at most `depth` (>= 1) chunks ahead. The source must outlive this,
  // and nothing else may use it meanwhile.
  explicit ReadAhead(PointSource& source, size_t depth = 2);
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;
  // Stops reading ahead; waits for the chunk being read, if any, to end.
  ~ReadAhead() override;

  // The source's info as it was when it delivered the last chunk Next() returned (the info
  // before the first chunk until then).
  const CloudInfo& info() const override { return info_; }
  // The source's chunks in order, then its end or its error; after either, empty batches.
  Result<PointBatch> Next() override;

 private:
  struct Ahead {
    Result<PointBatch> chunk;
    CloudInfo info;
  };
  void ReadOn();  // the reading thread

  PointSource& source_;
  const size_t depth_;
  CloudInfo info_;
  bool ended_ = false;  // Next() returned the end or an error
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Ahead> ahead_;  // under mutex_
  bool stopping_ = false;    // under mutex_
  std::thread reader_;       // last: starts once the rest is set
};

}  // namespace pcm
