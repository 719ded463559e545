// Leaf classes on real data: sharp edges of fandisk give crease and corner leaves.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/kd_tree.h"
#include "core/octree/octree.h"
#include "core/simplify/simplify.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

// The leaf's points grouped by the normal of the face each was sampled from.
struct NormalGroups {
  std::vector<Vec3f> directions;
  std::vector<uint32_t> counts;
};

NormalGroups GroupNormals(std::span<const Vec3f> normals) {
  NormalGroups g;
  const float same = std::cos(20.0f * 3.14159265f / 180);
  for (const Vec3f& n : normals) {
    size_t k = 0;
    while (k < g.directions.size() && g.directions[k].dot(n) < same) ++k;
    if (k == g.directions.size()) {
      g.directions.push_back(n);
      g.counts.push_back(0);
    }
    ++g.counts[k];
  }
  return g;
}

// Every leaf, special ones by the class they are simplified as (their neighbourhood's).
TEST(ClassifyTest, FandiskSharpEdgesGiveCreaseOrCornerLeavesAndFarLeavesAreFlat) {
  testing::SampledModel model = testing::SampleModel("fandisk.off", 1'000'000, 7);
  PointBatch& cloud = model.samples.points;  // normals = the sampled faces' normals
  const Octree octree = Octree::Build(cloud, OctreeOptions{});
  const LeafClasses classes = ClassifyLeaves(cloud, octree, SimplifyOptions{});
  const auto edges = testing::SharpEdges(model.mesh, 30);
  const float diagonal = BoundingBox(cloud.positions()).Diagonal();
  const auto edge_points = testing::SampleSegments(edges, 1e-4f * diagonal);
  const PointKdTree edge_tree(edge_points);
  const float cos30 = std::cos(30.0f * 3.14159265f / 180);

  uint64_t straddling = 0, straddling_feature = 0, far = 0, far_flat = 0;
  for (size_t i = 0; i < octree.leaves().size(); ++i) {
    const Leaf& leaf = octree.leaves()[i];
    const LeafClass c = classes.acts_as[i];
    const bool feature = c == LeafClass::kCrease || c == LeafClass::kCorner;
    const NormalGroups groups = GroupNormals(cloud.normals().subspan(leaf.begin, leaf.count));
    if (groups.counts.size() == 1) {
      const double side = octree.root().CellSide(leaf.key.level());
      const Vec3f corner = octree.root().NodeMin(leaf.key).cast<float>();
      const Vec3f centre = corner + Vec3f::Constant(static_cast<float>(side / 2));
      if (edge_tree.Nearest(centre).distance > 3 * side) {
        ++far;
        far_flat += c == LeafClass::kFlat;
      }
      continue;
    }
    // Straddles: two groups at more than 30°, the smaller with at least a quarter of the points.
    size_t big = 0;
    for (size_t k = 1; k < groups.counts.size(); ++k) {
      if (groups.counts[k] > groups.counts[big]) big = k;
    }
    size_t second = big == 0 ? 1 : 0;
    for (size_t k = 0; k < groups.counts.size(); ++k) {
      if (k != big && groups.counts[k] > groups.counts[second]) second = k;
    }
    if (groups.directions[big].dot(groups.directions[second]) < cos30 &&
        groups.counts[second] * 4 >= leaf.count && leaf.count >= 4) {
      ++straddling;
      straddling_feature += feature;
    }
  }
  const double feature_share = double(straddling_feature) / straddling;
  const double flat_share = double(far_flat) / far;
  std::printf(
      "fandisk 1M: %zu leaves; straddling sharp edges %lu, crease/corner %.1f %%; "
      "far from edges %lu, flat %.2f %%\n",
      octree.leaves().size(), straddling, 100 * feature_share, far, 100 * flat_share);
  ASSERT_GT(straddling, 1000u);
  ASSERT_GT(far, 50000u);
  EXPECT_GE(feature_share, 0.85);
  EXPECT_GE(flat_share, 0.99);
}

}  // namespace
}  // namespace pcm
