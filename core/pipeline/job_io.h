// What every job does at its edges: read a chunked source whole, write a batch to a sink in
// chunks, format numbers for header comments. Private to core/pipeline.
#pragma once

#include <chrono>
#include <string>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"

namespace pcm::pipeline_internal {

using Clock = std::chrono::steady_clock;
inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Reads every chunk of `source` into one batch with `attributes` (reserved from the declared
// count). CANCELLED when the context asks.
Result<PointBatch> ReadAll(PointSource& source, Attributes attributes, const JobContext& context);

// Writes `points` to `sink` in chunks of 64 k points.
Status WriteChunks(const PointBatch& points, PointSink& sink, const JobContext& context);

// Writes `points` to `sink` in chunks of 64 k points, then commits it.
Status WriteAll(const PointBatch& points, PointSink& sink, const JobContext& context);

// The shortest text that reads back as exactly `v` (0.1, not 0.10000000000000001).
std::string FormatDouble(double v);

}  // namespace pcm::pipeline_internal
