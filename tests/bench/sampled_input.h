// The benchmarks' input: the bunny sampled uniformly, as binary PLY float x y z (12 B a point),
// kept between runs so that a 50 M point cloud (600 MB) is sampled once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/base/status.h"
#include "core/io/mesh_file.h"

namespace pcm::bench {

// Where sampled inputs are kept between runs: $TMPDIR/pcm-bench-inputs (else
// /tmp/pcm-bench-inputs).
std::filesystem::path InputCacheDir();

// The path of `dir`/bunny-<points>.ply, sampled from `mesh` with seed 7 unless that file already
// holds a sample of this bench with `points` points (its header says so and its size fits).
// Then syncs the file system, so that writing the sample back does not overlap timed runs.
// Errors name the file.
Result<std::string> SampledBunny(const TriangleMesh& mesh, uint64_t points,
                                 const std::filesystem::path& dir);

}  // namespace pcm::bench
