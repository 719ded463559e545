// Uniform, area-weighted sampling of a triangle mesh's surface: dense clouds of any size from
// real models, for users (`pcm sample`), tests and benchmarks.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/base/random.h"
#include "core/base/status.h"
#include "core/io/mesh_file.h"
#include "core/io/point_stream.h"

namespace pcm {

// Points with the unit normal of the face each came from, and that face's index.
struct SurfaceSamples {
  PointBatch points{Attributes{.normals = true}};
  std::vector<uint32_t> faces;
};

class SurfaceSampler {
 public:
  // Fails with INVALID_ARGUMENT when the mesh has no face of positive area or an index is out of
  // range.
  static Result<SurfaceSampler> Create(const TriangleMesh& mesh, uint64_t seed);

  // The next `count` samples of this sampler's sequence; the sequence depends only on the mesh
  // and the seed, not on how it is split into calls.
  SurfaceSamples Next(size_t count);

 private:
  SurfaceSampler(const TriangleMesh& mesh, std::vector<double> cumulative_area, uint64_t seed);

  const TriangleMesh* mesh_;
  std::vector<double> cumulative_area_;  // cumulative_area_[i] = area of faces 0..i
  std::vector<Vec3f> face_normals_;
  Rng rng_;
};

// A PointSource that yields `count` samples (positions and face normals) in chunks.
// INVALID_ARGUMENT when `count` is 0 or above kMaxCloudPoints (core/base/point_limits.h).
// REQUIRES: `mesh` outlives the source.
Result<std::unique_ptr<PointSource>> OpenSurfaceSampler(const TriangleMesh& mesh, uint64_t count,
                                                        uint64_t seed,
                                                        size_t chunk_points = 64 * 1024);

}  // namespace pcm
