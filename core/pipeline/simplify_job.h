// One simplify job end to end (docs/architecture.md "One job, end to end"): a chunked source in, a
// chunked sink out, a summary back. The CLI's embedded mode and the server both run this.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "core/pipeline/engine.h"
#include "core/pipeline/job.h"
#include "core/simplify/simplify.h"

namespace pcm {

struct SimplifyJobSummary {
  SimplifyStats stats;
  std::string input_format;
  uint64_t outliers = 0;            // input points set aside (core/tiles/outlier_fence.h)
  uint64_t tiles = 1;               // tiles the engine cut the cloud into
  uint64_t peak_disk_bytes = 0;     // the most its files held at once
  double seconds_read = 0;          // the input read, and spilled and cut into tiles when large
  double seconds_first_output = 0;  // from the end of reading to the first output points
  double seconds_write = 0;
  double seconds_total = 0;
};

// Header comments the job writes, e.g. "pcm original_points 1000000".
std::vector<std::string> SimplifyHeaderComments(const SimplifyOptions& options,
                                                uint64_t original_points);

// Reads every chunk of `source`, simplifies with `options`, writes the compact cloud to the sink
// in chunks and commits it. On any error nothing is committed. Runs through the tiled engine
// within `engine`'s memory limit: a cloud that fits is one tile, in memory; a larger one is cut
// into tiles on disk under a job directory that is removed however the job ends, and its output
// is written tile by tile. The output does not depend on the tiling nor on `context.threads`.
Result<SimplifyJobSummary> RunSimplifyJob(PointSource& source, const SinkFactory& open_sink,
                                          const SimplifyOptions& options,
                                          const JobContext& context = {},
                                          const EngineOptions& engine = {});

}  // namespace pcm
