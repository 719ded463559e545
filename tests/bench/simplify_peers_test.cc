// The quality bench's peers (simplify_peers.h) against brute force on the fandisk at 50,000
// points, and its measures (quality_measures.h) on cases with known answers.
#include "tests/bench/simplify_peers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "core/geometry/box.h"
#include "core/geometry/kd_tree.h"
#include "tests/bench/quality_measures.h"
#include "tests/support/models.h"

namespace pcm::bench {
namespace {

constexpr size_t kPoints = 50'000;
constexpr size_t kTarget = 5'000;  // 10 %
constexpr uint64_t kSeed = 7;

using Cell = std::tuple<int64_t, int64_t, int64_t>;

const testing::SampledModel& Fandisk() {
  static const testing::SampledModel model = testing::SampleModel("fandisk.off", kPoints, kSeed);
  return model;
}

std::span<const Vec3f> Dense() { return Fandisk().samples.points.positions(); }

// PCL's cell (floor(p * (1 / leaf)) in float), or CGAL's (floor(x / epsilon) in double).
Cell PclCell(const Vec3f& p, float leaf) {
  const Eigen::Array3f c = (p.array() * (1.0f / leaf)).floor();
  return {int64_t(c.x()), int64_t(c.y()), int64_t(c.z())};
}
Cell CgalCell(const Vec3f& p, double epsilon) {
  const Eigen::Array3d c = (p.cast<double>().array() / epsilon).floor();
  return {int64_t(c.x()), int64_t(c.y()), int64_t(c.z())};
}

std::vector<Vec3f> Sorted(std::vector<Vec3f> points) {
  std::sort(points.begin(), points.end(), [](const Vec3f& a, const Vec3f& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  });
  return points;
}

// Largest distance from an output point to its nearest input point.
float FarthestFromInput(std::span<const Vec3f> output) {
  const PointKdTree tree(Dense());
  float farthest = 0;
  for (const Vec3f& p : output) farthest = std::max(farthest, tree.Nearest(p).distance);
  return farthest;
}

TEST(SimplifyPeersTest, EveryPeerReachesTheCountWithinHalfAPercent) {
  std::printf("fandisk, %zu points (seed %llu), target %zu\n", kPoints,
              static_cast<unsigned long long>(kSeed), kTarget);
  for (const Peer peer : kPeers) {
    const PeerRun run = RunPeerAtCount(peer, Dense(), kTarget);
    std::printf("  %-28s %s %.6g: %zu points in %d runs\n", PeerName(peer), PeerParameterName(peer),
                run.parameter, run.points.size(), run.runs);
    EXPECT_TRUE(run.reached.ok()) << run.reached.ToString();
    EXPECT_NEAR(double(run.points.size()), double(kTarget), 0.005 * kTarget) << PeerName(peer);
    EXPECT_LE(run.runs, CountSearchOptions{}.max_runs);
  }
}

TEST(SimplifyPeersTest, AClusterSizeBetweenTwoCountsIsReportedAsMissed) {
  // No whole size gives a count between those of sizes 6 and 7: the search says so and keeps the
  // nearer of the two.
  const size_t six = CgalHierarchySimplify(Dense(), 6, 1.0 / 3).size();
  const size_t seven = CgalHierarchySimplify(Dense(), 7, 1.0 / 3).size();
  const size_t target = (six + seven) / 2;
  ASSERT_GT(six - seven, 0.02 * target);
  const PeerRun run = RunPeerAtCount(Peer::kCgalHierarchySize, Dense(), target);
  EXPECT_EQ(run.reached.code(), StatusCode::kOutOfRange);
  EXPECT_NE(run.reached.message().find("size 6 gives"), std::string::npos) << run.reached.message();
  EXPECT_NE(run.reached.message().find("size 7 gives"), std::string::npos) << run.reached.message();
  EXPECT_TRUE(run.points.size() == six || run.points.size() == seven) << run.points.size();
}

TEST(SimplifyPeersTest, VoxelGridIsTheCentroidOfEveryOccupiedCell) {
  const float leaf = 0.02f * BoundingBox(Dense()).Diagonal();
  std::map<Cell, std::pair<Vec3d, int>> cells;
  for (const Vec3f& p : Dense()) {
    auto& [sum, count] = cells.try_emplace(PclCell(p, leaf), Vec3d::Zero(), 0).first->second;
    sum += p.cast<double>();
    ++count;
  }
  std::vector<Vec3f> expected;
  for (const auto& [cell, sum_count] : cells) {
    expected.push_back((sum_count.first / sum_count.second).cast<float>());
  }
  const std::vector<Vec3f> got = Sorted(VoxelGridCentroids(Dense(), leaf));
  expected = Sorted(std::move(expected));
  EXPECT_EQ(got, expected);
  EXPECT_LE(FarthestFromInput(got), std::sqrt(3.0f) * leaf);
}

TEST(SimplifyPeersTest, UniformSamplingKeepsTheInputPointNearestEachCellCentre) {
  const float leaf = 0.02f * BoundingBox(Dense()).Diagonal();
  std::map<Cell, Vec3f> nearest;
  for (const Vec3f& p : Dense()) {
    const Cell cell = PclCell(p, leaf);
    const Vec3f centre = (Eigen::Array3f(float(std::get<0>(cell)), float(std::get<1>(cell)),
                                         float(std::get<2>(cell))) +
                          0.5f) *
                         leaf;
    auto [it, inserted] = nearest.try_emplace(cell, p);
    if (!inserted && (p - centre).squaredNorm() < (it->second - centre).squaredNorm()) {
      it->second = p;
    }
  }
  std::vector<Vec3f> expected;
  for (const auto& [cell, p] : nearest) expected.push_back(p);
  EXPECT_EQ(Sorted(UniformSampling(Dense(), leaf)), Sorted(std::move(expected)));
}

TEST(SimplifyPeersTest, CgalGridKeepsOneInputPointOfEveryOccupiedCell) {
  const double epsilon = 0.02 * BoundingBox(Dense()).Diagonal();
  std::set<Cell> occupied;
  for (const Vec3f& p : Dense()) occupied.insert(CgalCell(p, epsilon));
  const std::vector<Vec3f> kept = CgalGridSimplify(Dense(), epsilon);
  std::set<Cell> kept_cells;
  for (const Vec3f& p : kept) kept_cells.insert(CgalCell(p, epsilon));
  EXPECT_EQ(kept.size(), kept_cells.size()) << "two kept points share a cell";
  EXPECT_EQ(kept_cells, occupied);
  EXPECT_EQ(FarthestFromInput(kept), 0.0f);
}

TEST(SimplifyPeersTest, HierarchyKeepsInputPoints) {
  EXPECT_EQ(FarthestFromInput(CgalHierarchySimplify(Dense(), 14, 1.0 / 3)), 0.0f);
  EXPECT_EQ(FarthestFromInput(CgalHierarchySimplify(Dense(), kPoints, 1e-4)), 0.0f);
}

// Kept points within 0.5 % of the diagonal of a sharp edge.
size_t NearSharpEdges(std::span<const Vec3f> kept) {
  const float diagonal = BoundingBox(Dense()).Diagonal();
  const std::vector<Vec3f> edges = testing::SampleSegments(
      testing::SharpEdges(Fandisk().mesh, kSharpEdgeDegrees), float(kEdgeSampleSpacing) * diagonal);
  const PointKdTree tree(edges);
  return std::count_if(kept.begin(), kept.end(), [&](const Vec3f& p) {
    return tree.Nearest(p).distance <= 5e-3f * diagonal;
  });
}

TEST(SimplifyPeersTest, VariationDrivenHierarchyKeepsMorePointsNearSharpEdges) {
  // The variation bound splits clusters across creases and leaves flat faces whole.
  const PeerRun by_size = RunPeerAtCount(Peer::kCgalHierarchySize, Dense(), kTarget);
  const PeerRun by_variation = RunPeerAtCount(Peer::kCgalHierarchyVariation, Dense(), kTarget);
  ASSERT_TRUE(by_size.reached.ok() && by_variation.reached.ok());
  const size_t size_near = NearSharpEdges(by_size.points);
  const size_t variation_near = NearSharpEdges(by_variation.points);
  std::printf("kept within 0.5 %% of a sharp edge: size-driven %zu, variation-driven %zu\n",
              size_near, variation_near);
  EXPECT_GT(variation_near, 2 * size_near);
}

TEST(QualityMeasuresTest, TheDenseCloudItselfScoresZeroAndInfinitePsnr) {
  const float diagonal = BoundingBox(Dense()).Diagonal();
  std::vector<Vec3f> edges = testing::SampleSegments(
      testing::SharpEdges(Fandisk().mesh, kSharpEdgeDegrees), float(kEdgeSampleSpacing) * diagonal);
  const std::vector<Vec3f> edge_copy = edges;
  auto reference = QualityReference::Build(Dense(), Fandisk().samples.points.normals(),
                                           Fandisk().mesh, std::move(edges));
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  EXPECT_EQ(reference->normals_estimated(), 0u);
  const QualityScores same = MeasureQuality(*reference, Dense());
  EXPECT_EQ(same.points, kPoints);
  EXPECT_EQ(same.hausdorff, 0);
  EXPECT_EQ(same.chamfer, 0);
  EXPECT_EQ(same.d1_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(same.d2_db, std::numeric_limits<double>::infinity());
  EXPECT_LT(same.surface_mean, 1e-6);  // float rounding of the samples
  // The edge samples as the kept cloud: every one kept, at distance 0.
  const QualityScores on_edges = MeasureQuality(*reference, edge_copy);
  ASSERT_TRUE(on_edges.edge_share && on_edges.edge_mean);
  EXPECT_EQ(*on_edges.edge_share, 1.0);
  EXPECT_EQ(*on_edges.edge_mean, 0.0);
}

TEST(QualityMeasuresTest, APlaneShiftedAlongItsNormalScoresTheShift) {
  // 101 × 101 points on the unit square z = 0, the mesh its two triangles, no sharp edges; the
  // kept cloud is the same grid at z = shift.
  constexpr float kShift = 0.01f;
  std::vector<Vec3f> grid, shifted;
  for (int i = 0; i <= 100; ++i) {
    for (int j = 0; j <= 100; ++j) {
      grid.emplace_back(i / 100.0f, j / 100.0f, 0.0f);
      shifted.emplace_back(i / 100.0f, j / 100.0f, kShift);
    }
  }
  TriangleMesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  auto reference = QualityReference::Build(grid, {}, square, {});
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  EXPECT_EQ(reference->normals_estimated(), grid.size());  // PCA of the plane: (0, 0, ±1)
  const double diagonal = std::sqrt(2.0);
  const QualityScores s = MeasureQuality(*reference, shifted);
  EXPECT_NEAR(s.hausdorff, kShift / diagonal, 1e-7);
  EXPECT_NEAR(s.chamfer, kShift / diagonal, 1e-7);
  EXPECT_NEAR(s.surface_mean, kShift / diagonal, 1e-7);
  const double psnr = 10 * std::log10(2.0 / (double(kShift) * kShift));  // peak² / shift²
  EXPECT_NEAR(s.d1_db, psnr, 1e-4);
  EXPECT_NEAR(s.d2_db, psnr, 1e-4);
  EXPECT_FALSE(s.edge_share.has_value());
  EXPECT_FALSE(s.edge_mean.has_value());
}

}  // namespace
}  // namespace pcm::bench
