// The simplify benchmark's scale series for the tiled engine: `pcm simplify --rate 0.1
// --memory-limit 512M` on the bunny sampled at growing sizes, then the 10 M cloud as one tile
// against the same cloud forced into tiles.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/io/mesh_file.h"

namespace pcm::bench {

struct ScaleOptions {
  std::vector<uint64_t> sizes;      // points, in the order run; the default 1 M, 10 M, 50 M
  std::filesystem::path input_dir;  // sampled inputs, kept between runs (SampledBunny)
  std::filesystem::path work_dir;   // outputs, removed after each row, and the jobs' --work-dir
};

// Runs the series and prints its tables and targets to stdout (errors to stderr). A missed
// target or a failed job does not stop the rest. Returns the number of targets missed, counting
// a failed job and outputs that differ as missed.
int RunScaleSeries(const TriangleMesh& mesh, const ScaleOptions& options);

}  // namespace pcm::bench
