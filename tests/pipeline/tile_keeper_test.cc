// TileKeeper over the engine's FileScratch: what one pass of SimplifyTiled puts comes back to the
// next as it was, read straight into place; a blob that does not hold what was written is
// DATA_LOSS naming the tile.
#include "core/simplify/tile_keeper.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/box.h"
#include "core/pipeline/tile_adapters.h"
#include "core/tiles/tile_storage.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"

namespace pcm::simplify_internal {
namespace {

class TileKeeperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    storage_ = LocalTileStorage();
    scratch_ = std::make_unique<pipeline_internal::FileScratch>(*storage_, dir_.path());
    const auto model = pcm::testing::SampleModel("bunny.off", 20'000, 11);
    points_ = model.samples.points.Clone();
    root_ = Cube::Around(BoundingBox(points_.positions()), 1e-3);
    tree_ = Octree::Build(points_, root_, OctreeOptions{});
  }

  SortedTile Sorted() const {
    PointBatch positions;
    positions.Resize(points_.size());
    std::copy(points_.positions().begin(), points_.positions().end(),
              positions.positions().begin());
    return SortedTile{std::move(positions),
                      Octree::FromLeaves(root_, {tree_.leaves().begin(), tree_.leaves().end()})};
  }

  void ExpectSameLeaves(std::span<const Leaf> leaves) const {
    ASSERT_EQ(leaves.size(), tree_.leaves().size());
    for (size_t i = 0; i < leaves.size(); ++i) {
      ASSERT_EQ(leaves[i].key, tree_.leaves()[i].key) << "leaf " << i;
      ASSERT_EQ(leaves[i].begin, tree_.leaves()[i].begin) << "leaf " << i;
      ASSERT_EQ(leaves[i].count, tree_.leaves()[i].count) << "leaf " << i;
    }
  }
  void ExpectSamePositions(std::span<const Vec3f> positions) const {
    ASSERT_EQ(positions.size(), points_.size());
    for (size_t i = 0; i < positions.size(); ++i) {
      ASSERT_EQ(positions[i], points_.positions()[i]) << "point " << i;
    }
  }

  pcm::testing::ScratchDir dir_;
  std::unique_ptr<TileStorage> storage_;
  std::unique_ptr<pipeline_internal::FileScratch> scratch_;
  PointBatch points_;  // in leaf order
  Cube root_;
  Octree tree_;
};

TEST_F(TileKeeperTest, SortedTilesAndResultsComeBackAsTheyWere) {
  TileKeeper keeper(scratch_.get(), 3, root_);
  ASSERT_TRUE(keeper.PutSorted(2, Sorted()).ok());
  EXPECT_GT(dir_.EntryCount(), 0u);

  const auto sorted = keeper.Sorted(2);
  ASSERT_TRUE(sorted.ok()) << sorted.status().ToString();
  ExpectSameLeaves((*sorted)->leaves());
  ExpectSamePositions((*sorted)->points.positions());

  TileKeeper::Points reuse;
  ASSERT_TRUE(keeper.LoadPoints(2, reuse).ok());
  ExpectSameLeaves(reuse.Leaves());
  ExpectSamePositions(reuse.Positions());

  const auto leaves = keeper.Leaves(2);
  ASSERT_TRUE(leaves.ok());
  ExpectSameLeaves((*leaves)->leaves());
  // Two leaves apart: two reads, one after the other.
  const std::vector<Leaf> some = {tree_.leaves()[3], tree_.leaves()[40]};
  const auto of_some = keeper.PointsOf(2, some);
  ASSERT_TRUE(of_some.ok());
  ASSERT_EQ(of_some->size(), size_t{some[0].count} + some[1].count);
  EXPECT_EQ((*of_some)[0], points_.positions()[some[0].begin]);
  EXPECT_EQ(of_some->back(), points_.positions()[some[1].begin + some[1].count - 1]);

  LeafResults results;
  const size_t n = tree_.leaves().size();
  results.summaries.resize(n);
  for (size_t i = 0; i < n; ++i) {
    results.normals.push_back(Vec3f(float(i), 1, -float(i)));
    results.sign.push_back(i % 3 == 0 ? -1 : 1);
    results.part.push_back(static_cast<uint32_t>(i / 7));
  }
  const LeafResults expected = results;
  ASSERT_TRUE(keeper.PutResults(2, std::move(results)).ok());
  const auto back = keeper.Results(2);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ((*back)->summaries.size(), n);
  EXPECT_EQ((*back)->normals, expected.normals);
  EXPECT_EQ((*back)->sign, expected.sign);
  EXPECT_EQ((*back)->part, expected.part);
  EXPECT_TRUE((*back)->geometries.empty());

  keeper.Drop(2);
  EXPECT_EQ(dir_.EntryCount(), 0u);
}

TEST_F(TileKeeperTest, ABlobThatDoesNotHoldWhatWasWrittenIsDataLoss) {
  TileKeeper keeper(scratch_.get(), 2, root_);
  ASSERT_TRUE(keeper.PutSorted(1, Sorted()).ok());
  const auto written = scratch_->Read(1, "sorted", 0, ~uint64_t{0});
  ASSERT_TRUE(written.ok());
  // The blob replaced behind the keeper's back: whole but with its leaves' count one too many,
  // then cut to its first half.
  std::vector<uint8_t> wrong_count = *written;
  ++wrong_count[0];
  const std::vector<uint8_t> cut(written->begin(), written->begin() + written->size() / 2);
  for (const auto& [what, bytes] : {std::pair{"a wrong count", wrong_count}, {"a cut blob", cut}}) {
    ASSERT_TRUE(scratch_->Write(1, "sorted", bytes).ok());
    const auto sorted = keeper.Sorted(1);
    ASSERT_FALSE(sorted.ok()) << what;
    EXPECT_EQ(sorted.status().code(), StatusCode::kDataLoss) << what;
    // Named by its tile, or by the tile's file.
    const std::string& message = sorted.status().message();
    EXPECT_TRUE(message.find("tile 1") != std::string::npos ||
                message.find("1.sorted") != std::string::npos)
        << what << ": " << message;
    TileKeeper::Points reuse;
    EXPECT_EQ(keeper.LoadPoints(1, reuse).code(), StatusCode::kDataLoss) << what;
  }
}

}  // namespace
}  // namespace pcm::simplify_internal
