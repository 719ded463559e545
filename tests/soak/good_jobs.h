// The soak run's good jobs: Simplify, Refine and Compare on small clouds sampled from the bundled
// models, each run once in process at start (the core pipeline, as `pcm` runs it without
// --server), whose output every remote run must repeat byte for byte.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "client/remote.h"
#include "core/base/status.h"
#include "core/compare/compare.h"
#include "core/geometry/point_batch.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::soak {

enum class GoodKind { kSimplify, kRefine, kCompare };

struct GoodJob {
  GoodKind kind = GoodKind::kSimplify;
  std::string name{};   // for the report, e.g. "simplify fandisk 30000 rate 0.1"
  std::string input{};  // the cloud's file (Compare: the original)
  SimplifyOptions simplify{};
  RefineOptions refine{};
  bool pcmz_output = false;  // Simplify, Refine: the output as .pcmz (coded by the server)
  std::string test{};        // Compare: the test cloud's file
  std::string mesh{};        // Compare: the mesh file, or empty
  CompareMode mode = CompareMode::kAuto;

  // The local run's output file bytes; for Compare, the report without its timings.
  std::string expected{};
  // Simplify, Refine: the cloud as the remote client sends it (its header and its points, with
  // the planes it sends), for the hostile streams to take apart.
  v1::CloudHeader cloud{};
  PointBatch points{};
};

// Samples fandisk and bunny (from `data_dir`) with `seed` into `dir`, and runs every good job
// locally there. Errors: the readers', the sampler's and the jobs' own.
Result<std::vector<GoodJob>> PrepareGoodJobs(const std::filesystem::path& dir,
                                             const std::string& data_dir, uint64_t seed);

// Runs `job` on the server `remote` names, writing its output to `output_stem` plus the
// extension (removed afterwards): true when the answer is the local run's, byte for byte (for
// Compare: the report but for its timings). The call's error otherwise (its gRPC code kept).
Result<bool> RunRemotely(const GoodJob& job, const client::RemoteOptions& remote,
                         const std::string& output_stem);

}  // namespace pcm::soak
