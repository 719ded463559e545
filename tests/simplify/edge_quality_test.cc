// The reason for the method: at the same output count, the compact cloud keeps sharp edges
// better than the plain alternative, a voxel grid (one centroid per occupied cell).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/kd_tree.h"
#include "core/simplify/simplify.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

std::vector<uint64_t> CellKeys(std::span<const Vec3f> points, const Vec3f& origin, float cell) {
  std::vector<uint64_t> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Array3f q = ((points[i] - origin) / cell).array().floor();
    keys[i] = (uint64_t(q.x()) << 42) | (uint64_t(q.y()) << 21) | uint64_t(q.z());
  }
  return keys;
}

// Voxel-grid baseline: cell size bisected until the occupied-cell count is within 0.5 % of
// `target`; returns the cells' centroids.
std::vector<Vec3f> VoxelGrid(std::span<const Vec3f> points, size_t target) {
  const Box3f box = BoundingBox(points);
  float lo = box.Diagonal() * 1e-5f, hi = box.Diagonal();
  std::vector<uint64_t> keys;
  for (int it = 0; it < 40; ++it) {
    const float cell = std::sqrt(lo * hi);
    keys = CellKeys(points, box.min, cell);
    std::sort(keys.begin(), keys.end());
    const size_t cells = std::unique(keys.begin(), keys.end()) - keys.begin();
    if (std::abs(double(cells) - double(target)) < 0.005 * target) break;
    (cells > target ? lo : hi) = cell;
  }
  const float cell = std::sqrt(lo * hi);
  keys = CellKeys(points, box.min, cell);
  std::vector<std::pair<uint64_t, uint32_t>> order(points.size());
  for (uint32_t i = 0; i < points.size(); ++i) order[i] = {keys[i], i};
  std::sort(order.begin(), order.end());
  std::vector<Vec3f> centroids;
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin;
    Vec3d sum = Vec3d::Zero();
    while (end < order.size() && order[end].first == order[begin].first) {
      sum += points[order[end++].second].cast<double>();
    }
    centroids.push_back((sum / double(end - begin)).cast<float>());
    begin = end;
  }
  return centroids;
}

struct EdgeScores {
  double near_share = 0;  // edge samples with a kept point within 0.1 % of the diagonal
  double mean_distance = 0;
  double hausdorff = 0;  // symmetric, to the dense cloud
};

EdgeScores Score(std::span<const Vec3f> kept, std::span<const Vec3f> dense,
                 std::span<const Vec3f> edge_samples, float diagonal) {
  EdgeScores s;
  const PointKdTree kept_tree(kept), dense_tree(dense);
  size_t near = 0;
  for (const Vec3f& e : edge_samples) {
    const float d = kept_tree.Nearest(e).distance;
    near += d <= 1e-3f * diagonal;
    s.mean_distance += d;
  }
  s.near_share = double(near) / edge_samples.size();
  s.mean_distance /= edge_samples.size();
  for (const Vec3f& p : dense)
    s.hausdorff = std::max<double>(s.hausdorff, kept_tree.Nearest(p).distance);
  for (const Vec3f& p : kept)
    s.hausdorff = std::max<double>(s.hausdorff, dense_tree.Nearest(p).distance);
  return s;
}

TEST(EdgeQualityTest, FandiskAtTenPercentKeepsSharpEdgesBetterThanAVoxelGrid) {
  const auto model = testing::SampleModel("fandisk.off", 1'000'000, 7);
  const auto dense = model.samples.points.positions();
  const float diagonal = BoundingBox(dense).Diagonal();
  const auto edges = testing::SharpEdges(model.mesh, 30);
  const auto edge_samples = testing::SampleSegments(edges, 2e-4f * diagonal);

  PointBatch cloud;
  cloud.AppendAll(model.samples.points);
  SimplifyOptions options;
  options.rate = 0.1;
  auto ours = Simplify(std::move(cloud), options);
  ASSERT_TRUE(ours.ok());
  const auto grid = VoxelGrid(dense, ours->points.size());
  const EdgeScores a = Score(ours->points.positions(), dense, edge_samples, diagonal);
  const EdgeScores b = Score(grid, dense, edge_samples, diagonal);
  std::printf("fandisk 1M -> 10 %%: %zu sharp edges, %zu edge samples\n", edges.size(),
              edge_samples.size());
  std::printf(
      "  pcm        %7zu points: within 0.1 %% of edges %.1f %%, mean %.3e, Hausdorff %.3e"
      " (diagonal %.3f)\n",
      ours->points.size(), 100 * a.near_share, a.mean_distance, a.hausdorff, diagonal);
  std::printf(
      "  voxel grid %7zu points: within 0.1 %% of edges %.1f %%, mean %.3e, Hausdorff %.3e\n",
      grid.size(), 100 * b.near_share, b.mean_distance, b.hausdorff);
  EXPECT_NEAR(double(grid.size()), double(ours->points.size()), 0.01 * ours->points.size());
  EXPECT_GT(a.near_share, b.near_share);
  EXPECT_LT(a.mean_distance, b.mean_distance);
  // Measured 1.17 × (4.89e-3 vs 4.16e-3): flat areas are sampled on a grid too, but keep original
  // points where the voxel grid keeps centroids.
  EXPECT_LE(a.hausdorff, 1.25 * b.hausdorff);
}

}  // namespace
}  // namespace pcm
