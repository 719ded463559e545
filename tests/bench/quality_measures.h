// How well a simplified cloud represents the dense cloud and the surface it was sampled from, by
// pcm's own metric code (core/compare): Hausdorff and Chamfer distances, D1 and D2 PSNR as
// `pcm compare` computes them, the kept points' distance to the mesh, and how closely kept
// points follow the mesh's sharp edges. Every distance is divided by the dense cloud's
// bounding-box diagonal.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/compare/mesh_distance.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/point_batch.h"
#include "core/io/mesh_file.h"

namespace pcm::bench {

// The sharp-edge protocol of tests/simplify/edge_quality_test.cc: mesh edges whose faces' normals
// differ by more than kSharpEdgeDegrees (tests/support/models.h SharpEdges), sampled every
// kEdgeSampleSpacing diagonals (SampleSegments); an edge sample is kept when a kept point lies
// within kEdgeNearDistance diagonals.
inline constexpr double kSharpEdgeDegrees = 30;
inline constexpr double kEdgeSampleSpacing = 2e-4;
inline constexpr double kEdgeNearDistance = 1e-3;

// What every simplified cloud of one dense cloud is measured against, built once.
class QualityReference {
 public:
  // `dense`: the dense cloud's positions, which must outlive the reference. `normals`: its unit
  // normals, used for D2 as `pcm compare` uses an original's normals (where one is missing or
  // zero, the PCA of its 16 nearest points, as compare does); empty for none. `mesh`: the surface
  // the cloud was sampled from. `edge_samples`: points along the mesh's sharp edges, empty when
  // it has none. INVALID_ARGUMENT for an empty cloud, a zero diagonal, normals of another count
  // or a bad mesh.
  static Result<QualityReference> Build(std::span<const Vec3f> dense,
                                        std::span<const Vec3f> normals, const TriangleMesh& mesh,
                                        std::vector<Vec3f> edge_samples);

  std::span<const Vec3f> dense() const { return dense_; }
  const PointKdTree& tree() const { return tree_; }  // over dense()
  const TriangleBvh& bvh() const { return bvh_; }
  std::span<const Vec3f> normals() const { return normals_; }  // one a dense point, for D2
  std::span<const Vec3f> edge_samples() const { return edge_samples_; }
  double diagonal() const { return diagonal_; }
  uint64_t normals_estimated() const { return normals_estimated_; }  // by PCA

 private:
  QualityReference(std::span<const Vec3f> dense, TriangleBvh bvh);

  std::span<const Vec3f> dense_;
  PointKdTree tree_;
  TriangleBvh bvh_;
  std::vector<Vec3f> normals_;
  std::vector<Vec3f> edge_samples_;
  double diagonal_ = 0;
  uint64_t normals_estimated_ = 0;
};

// Distances in diagonals of the dense cloud's bounding box.
struct QualityScores {
  size_t points = 0;
  double hausdorff = 0;  // symmetric, kept <-> dense
  double chamfer = 0;    // the mean of the two directions' mean nearest-neighbour distances
  // Share of edge samples with a kept point within kEdgeNearDistance, and their mean distance to
  // the nearest kept point; nullopt when the mesh has no sharp edges.
  std::optional<double> edge_share;
  std::optional<double> edge_mean;
  double d1_db = 0;         // D1 PSNR, peak = the diagonal; +infinity for identical clouds
  double d2_db = 0;         // D2 PSNR (core/compare/cloud_distances.h)
  double surface_mean = 0;  // mean distance from the kept points to the mesh
};

// Scores `kept` against the reference. Parallel (TBB) and deterministic. REQUIRES: kept not empty
// and fewer than 2^32 points.
QualityScores MeasureQuality(const QualityReference& reference, std::span<const Vec3f> kept);

}  // namespace pcm::bench
