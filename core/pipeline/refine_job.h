// One refine job end to end: a compact cloud's chunks in (with normals, as pcm simplify writes
// them), the dense cloud out through a sink, a summary back. The CLI and the server both run it.
#pragma once

#include <string>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "core/pipeline/engine.h"
#include "core/pipeline/job.h"
#include "core/refine/refine.h"

namespace pcm {

struct RefineJobSummary {
  RefineStats stats;
  std::string input_format;
  double seconds_read = 0;
  double seconds_write = 0;
  double seconds_total = 0;
};

// Header comments the refined file carries, e.g. "pcm refined_from 100000".
std::vector<std::string> RefineHeaderComments(const RefineOptions& options, uint64_t input_points,
                                              std::optional<uint64_t> original_points);

// Reads `source` whole, refines it and writes the result through the sink, committing it only
// on success. The options' original point count, when not set, comes from the source's
// "pcm original_points" header comment. The output does not depend on `context.threads`.
// Refinement runs as one tile in memory: RESOURCE_EXHAUSTED, before reading the input when its
// count is declared, when the output asked for would not fit engine.memory_limit.
Result<RefineJobSummary> RunRefineJob(PointSource& source, const SinkFactory& open_sink,
                                      RefineOptions options, const JobContext& context = {},
                                      const EngineOptions& engine = {});

}  // namespace pcm
