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
  uint64_t outliers = 0;  // input points set aside (core/tiles/outlier_fence.h)
  size_t tiles = 1;       // the most tiles a round was cut into; 1 when refined whole in memory
  uint64_t peak_disk_bytes = 0;  // about the most the job's files held at once
  double seconds_read = 0;
  double seconds_write = 0;
  double seconds_total = 0;
};

// Header comments the refined file carries, e.g. "pcm refined_from 100000".
std::vector<std::string> RefineHeaderComments(const RefineOptions& options, uint64_t input_points,
                                              std::optional<uint64_t> original_points);

// The options a refine job runs with on a source described by `info`: the original point count,
// when not set, comes from its "pcm original_points" header comment.
RefineOptions WithRecordedOriginal(RefineOptions options, const CloudInfo& info);

// The output count a refine job asks for, known before reading when the source declares its
// point count (nullopt when it does not): RefineTarget's errors, so a target beyond what a job can
// hold is refused before any work.
Result<std::optional<uint64_t>> PlannedRefineTarget(const RefineOptions& options,
                                                    const CloudInfo& info);

// Refines `source` and writes the result through the sink, committing it only on success. The
// options' original point count, when not set, comes from the source's "pcm original_points"
// header comment. An output that fits engine.memory_limit is refined whole in memory; a larger
// one round by round in tiles on disk under engine.work_dir (RefineRoundTiled), with the same
// bytes. The output does not depend on `context.threads` or on the tiling (except when the
// target is the input's count: then the input is copied, in tile order when it was tiled).
// Errors: the source's; INVALID_ARGUMENT for bad options; RESOURCE_EXHAUSTED naming the file for
// a full disk; CANCELLED. The job's files are removed however it ends.
Result<RefineJobSummary> RunRefineJob(PointSource& source, const SinkFactory& open_sink,
                                      RefineOptions options, const JobContext& context = {},
                                      const EngineOptions& engine = {});

}  // namespace pcm
