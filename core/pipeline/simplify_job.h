// One simplify job end to end (ARCHITECTURE.md "One job, end to end"): a chunked source in, a
// chunked sink out, a summary back. The CLI's embedded mode and the server both run this.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/io/point_stream.h"
#include "core/pipeline/job.h"
#include "core/simplify/simplify.h"

namespace pcm {

struct SimplifyJobSummary {
  SimplifyStats stats;
  std::string input_format;
  double seconds_read = 0;
  double seconds_write = 0;
  double seconds_total = 0;
};

// Header comments the job writes, e.g. "pcm original_points 1000000".
std::vector<std::string> SimplifyHeaderComments(const SimplifyOptions& options,
                                                uint64_t original_points);

// Reads every chunk of `source`, simplifies with `options`, writes the compact cloud to the sink
// in chunks and commits it. On any error nothing is committed. Runs parallel steps on
// `context.threads` threads; the output does not depend on that number.
Result<SimplifyJobSummary> RunSimplifyJob(PointSource& source, const SinkFactory& open_sink,
                                          const SimplifyOptions& options,
                                          const JobContext& context = {});

}  // namespace pcm
