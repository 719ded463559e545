// Where pcm's compact cloud stands among the well-known simplifiers at its own point count, on
// fandisk (a CAD part) and the bunny (a scan) at 10 %, sampled at 200,000 points: no peer is at
// least as good on every measure, and each measure stays within the margin measured against the
// best peer there (the quality bench prints the same at 1 M points). A change that loses ground
// on any measure fails here; one that gains should tighten the margin.
#include <algorithm>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "core/simplify/simplify.h"
#include "tests/bench/quality_measures.h"
#include "tests/bench/simplify_peers.h"
#include "tests/support/models.h"

namespace pcm::bench {
namespace {

struct Standing {
  QualityScores pcm;
  std::vector<QualityScores> peers;  // those that reached pcm's count

  double Best(double QualityScores::*measure, bool larger_is_better) const {
    double best = peers.front().*measure;
    for (const QualityScores& p : peers) {
      best = larger_is_better ? std::max(best, p.*measure) : std::min(best, p.*measure);
    }
    return best;
  }
  bool Dominated() const {
    for (const QualityScores& p : peers) {
      const bool edges =
          !pcm.edge_share || (*p.edge_share >= *pcm.edge_share && *p.edge_mean <= *pcm.edge_mean);
      if (p.hausdorff <= pcm.hausdorff && p.chamfer <= pcm.chamfer && edges &&
          p.d1_db >= pcm.d1_db && p.d2_db >= pcm.d2_db && p.surface_mean <= pcm.surface_mean) {
        return true;
      }
    }
    return false;
  }
};

Standing Measure(const std::string& model_name) {
  const auto model = testing::SampleModel(model_name, 200'000, 7);
  const auto dense = model.samples.points.positions();
  const float diagonal = BoundingBox(dense).Diagonal();
  auto reference = QualityReference::Build(
      dense, model.samples.points.normals(), model.mesh,
      testing::SampleSegments(testing::SharpEdges(model.mesh, kSharpEdgeDegrees),
                              float(kEdgeSampleSpacing) * diagonal));
  EXPECT_TRUE(reference.ok());
  PointBatch cloud;
  cloud.AppendAll(model.samples.points);
  SimplifyOptions options;
  options.rate = 0.1;
  auto ours = Simplify(std::move(cloud), options);
  EXPECT_TRUE(ours.ok());
  Standing standing;
  standing.pcm = MeasureQuality(*reference, ours->points.positions());
  for (const Peer peer : kPeers) {
    const PeerRun run = RunPeerAtCount(peer, dense, ours->points.size());
    if (!run.reached.ok()) continue;
    standing.peers.push_back(MeasureQuality(*reference, run.points));
  }
  std::printf("%s: pcm Hausdorff %.3e Chamfer %.3e D1 %.2f D2 %.2f surface %.2e; %zu peers\n",
              model_name.c_str(), standing.pcm.hausdorff, standing.pcm.chamfer, standing.pcm.d1_db,
              standing.pcm.d2_db, standing.pcm.surface_mean, standing.peers.size());
  return standing;
}

TEST(ParetoPositionTest, FandiskAtTenPercent) {
  const Standing s = Measure("fandisk.off");
  ASSERT_GE(s.peers.size(), 4u);
  EXPECT_FALSE(s.Dominated());
  // Measured: edge share 30.8 % against the variation-driven hierarchy's 19.1 %, edge mean 1.715e-3
  // against 1.913e-3; D2 76.5 dB against 77.7 (that hierarchy, whose Hausdorff is 10 times
  // pcm's); Hausdorff 1.23 × the voxel grid's; Chamfer 1.11 × the size-driven hierarchy's; D1
  // 0.92 dB below the voxel grid's.
  double best_share = 0, best_mean = 1;
  for (const QualityScores& p : s.peers) {
    best_share = std::max(best_share, *p.edge_share);
    best_mean = std::min(best_mean, *p.edge_mean);
  }
  EXPECT_GE(*s.pcm.edge_share, 1.5 * best_share);
  EXPECT_LE(*s.pcm.edge_mean, best_mean);
  EXPECT_LE(s.pcm.hausdorff, 1.26 * s.Best(&QualityScores::hausdorff, false));
  EXPECT_LE(s.pcm.chamfer, 1.13 * s.Best(&QualityScores::chamfer, false));
  EXPECT_GE(s.pcm.d1_db, s.Best(&QualityScores::d1_db, true) - 1.1);
  EXPECT_GE(s.pcm.d2_db, s.Best(&QualityScores::d2_db, true) - 1.5);
  EXPECT_LE(s.pcm.surface_mean, 1e-7);
}

TEST(ParetoPositionTest, BunnyAtTenPercent) {
  const Standing s = Measure("bunny.off");
  ASSERT_GE(s.peers.size(), 4u);
  EXPECT_FALSE(s.Dominated());
  // Measured: D2 77.80 dB, the best (the size-driven hierarchy 77.59); Hausdorff 1.23 × the voxel
  // grid's; Chamfer 1.08 × the size-driven hierarchy's; D1 0.56 dB below it; on the surface
  // (3.3e-9, float rounding).
  EXPECT_GE(s.pcm.d2_db, s.Best(&QualityScores::d2_db, true));
  EXPECT_LE(s.pcm.hausdorff, 1.26 * s.Best(&QualityScores::hausdorff, false));
  EXPECT_LE(s.pcm.chamfer, 1.10 * s.Best(&QualityScores::chamfer, false));
  EXPECT_GE(s.pcm.d1_db, s.Best(&QualityScores::d1_db, true) - 0.7);
  EXPECT_LE(s.pcm.surface_mean, 1e-8);
}

}  // namespace
}  // namespace pcm::bench
