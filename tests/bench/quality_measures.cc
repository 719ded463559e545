#include "tests/bench/quality_measures.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/compare/cloud_distances.h"
#include "core/geometry/box.h"

namespace pcm::bench {
namespace {

// `pcm compare`'s default (CompareOptions::normal_neighbours) for points without a normal.
constexpr int kNormalNeighbours = 16;

}  // namespace

QualityReference::QualityReference(std::span<const Vec3f> dense, TriangleBvh bvh)
    : dense_(dense), tree_(dense), bvh_(std::move(bvh)) {}

Result<QualityReference> QualityReference::Build(std::span<const Vec3f> dense,
                                                 std::span<const Vec3f> normals,
                                                 const TriangleMesh& mesh,
                                                 std::vector<Vec3f> edge_samples) {
  if (dense.empty()) return InvalidArgumentError("the dense cloud has no points");
  if (dense.size() >= std::numeric_limits<uint32_t>::max()) {
    return InvalidArgumentError("the dense cloud has " + std::to_string(dense.size()) +
                                " points; at most 2^32 - 1 are measured");
  }
  if (!normals.empty() && normals.size() != dense.size()) {
    return InvalidArgumentError("the dense cloud has " + std::to_string(dense.size()) +
                                " points but " + std::to_string(normals.size()) + " normals");
  }
  const double diagonal = BoundingBox(dense).Diagonal();
  if (!(diagonal > 0)) {
    return InvalidArgumentError(
        "the dense cloud's bounding box has zero diagonal: nothing to normalise distances by");
  }
  auto bvh = TriangleBvh::Build(mesh);
  if (!bvh.ok()) return bvh.status().WithContext("mesh");
  QualityReference reference(dense, std::move(bvh).value());
  reference.diagonal_ = diagonal;
  reference.normals_ = ReferenceNormals(reference.tree_, dense, normals, kNormalNeighbours,
                                        reference.normals_estimated_);
  reference.edge_samples_ = std::move(edge_samples);
  return reference;
}

QualityScores MeasureQuality(const QualityReference& reference, std::span<const Vec3f> kept) {
  assert(!kept.empty() && kept.size() < std::numeric_limits<uint32_t>::max());
  const PointKdTree kept_tree(kept);
  const std::span<const Vec3f> dense = reference.dense();
  const NearestMatch kept_to_dense = MatchNearest(reference.tree(), dense, kept);
  const NearestMatch dense_to_kept = MatchNearest(kept_tree, kept, dense);
  const CloudMetrics metrics = ComputeCloudMetrics(dense, kept, reference.normals(), kept_to_dense,
                                                   dense_to_kept, reference.diagonal());
  QualityScores scores;
  scores.points = kept.size();
  scores.hausdorff = metrics.normalised.hausdorff;
  scores.chamfer = metrics.normalised.chamfer;
  scores.d1_db = metrics.d1.psnr_db;
  scores.d2_db = metrics.d2.psnr_db;
  scores.surface_mean =
      DistancesToMesh(reference.bvh(), kept, reference.diagonal()).normalised.mean;

  const std::span<const Vec3f> edges = reference.edge_samples();
  if (!edges.empty()) {
    const NearestMatch edge_to_kept = MatchNearest(kept_tree, kept, edges);
    const double near = kEdgeNearDistance * reference.diagonal();
    size_t within = 0;
    double sum = 0;
    for (const double d_sq : edge_to_kept.distance_sq) {
      within += d_sq <= near * near;
      sum += std::sqrt(d_sq);
    }
    scores.edge_share = double(within) / double(edges.size());
    scores.edge_mean = sum / double(edges.size()) / reference.diagonal();
  }
  return scores;
}

}  // namespace pcm::bench
