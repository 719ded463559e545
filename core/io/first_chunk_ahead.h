// A source read one chunk ahead, so that what a reader settles only on reading its first point
// (CloudInfo::origin) is known before anything is passed on: the remote client sends the
// cloud's header, origin included, before its first chunk.
#pragma once

#include <optional>

#include "core/io/point_stream.h"

namespace pcm {

class FirstChunkAhead final : public PointSource {
 public:
  // Reads the first chunk of `source` (which must outlive this); its error, if any, is the
  // first Next()'s.
  explicit FirstChunkAhead(PointSource& source) : source_(source), first_(source.Next()) {}

  const CloudInfo& info() const override { return source_.info(); }
  Result<PointBatch> Next() override {
    if (!first_) return source_.Next();
    Result<PointBatch> first = std::move(*first_);
    first_.reset();
    return first;
  }

 private:
  PointSource& source_;
  std::optional<Result<PointBatch>> first_;
};

}  // namespace pcm
