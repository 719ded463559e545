// What every job does at its edges: read a chunked source whole, write a batch to a sink in
// chunks, format numbers for header comments. Private to core/pipeline.
#pragma once

#include <chrono>
#include <new>
#include <stdexcept>
#include <string>

#include <tbb/task_arena.h>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"

namespace pcm::pipeline_internal {

using Clock = std::chrono::steady_clock;
inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// arena.execute(run): the job it returns, or RESOURCE_EXHAUSTED when it runs out of memory
// (std::bad_alloc, or std::length_error from a vector asked for more than it can hold), so the
// job's scope unwinds and removes its files rather than ending in std::terminate.
template <typename Run>
auto ExecuteInArena(tbb::task_arena& arena, Run run) -> decltype(run()) {
  try {
    return arena.execute(run);
  } catch (const std::bad_alloc&) {
    return ResourceExhaustedError(
        "out of memory: the process could not allocate what the job needed (is the memory "
        "limit above what it may use?)");
  } catch (const std::length_error&) {
    return ResourceExhaustedError("out of memory: the job asked for more than a vector can hold");
  }
}

// Reads every chunk of `source` into one batch with `attributes` (room reserved from the
// declared count, up to 16 Mi points). CANCELLED when the context asks.
Result<PointBatch> ReadAll(PointSource& source, Attributes attributes, const JobContext& context);

// `source` as it is, but that a chunk with a normal whose length is more than `tolerance` off 1
// ends it with INVALID_ARGUMENT naming the point's index in the source, the normal and its
// length, as the chunk arrives (refinement renormalises the others). Sources without normals
// pass as they are.
class UnitNormalCheck final : public PointSource {
 public:
  UnitNormalCheck(PointSource& source, float tolerance) : source_(source), tolerance_(tolerance) {}
  const CloudInfo& info() const override { return source_.info(); }
  Result<PointBatch> Next() override;

 private:
  PointSource& source_;
  float tolerance_;
  uint64_t points_ = 0;  // delivered so far
};

// Writes `points` to `sink` in chunks of 64 k points.
Status WriteChunks(const PointBatch& points, PointSink& sink, const JobContext& context);

// Writes `points` to `sink` in chunks of 64 k points, then commits it.
Status WriteAll(const PointBatch& points, PointSink& sink, const JobContext& context);

// The shortest text that reads back as exactly `v` (0.1, not 0.10000000000000001).
std::string FormatDouble(double v);

}  // namespace pcm::pipeline_internal
