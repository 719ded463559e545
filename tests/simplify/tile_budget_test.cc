// The budget of a tiled simplify (core/simplify/tile_budget.h): leaves split into tiles keep what
// they keep as one run.
#include "core/simplify/tile_budget.h"

#include <algorithm>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "core/base/random.h"
#include "core/simplify/budget.h"
#include "core/simplify/tile_keeper.h"

namespace pcm::simplify_internal {
namespace {

std::vector<LeafBudget> MixedLeaves(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<LeafBudget> leaves(n);
  for (size_t i = 0; i < n; ++i) {
    const auto available = static_cast<uint32_t>(1 + rng.Below(40));
    switch (rng.Below(4)) {
      case 0:
        leaves[i] = {2, available, 2};  // a crease
        break;
      case 1:
        leaves[i] = {0, 0, 1};  // merged into another
        break;
      default:
        leaves[i] = {0, available, 1.0f + rng.Below(3)};  // flat, weight 1 to 3
    }
    if (i % 97 == 0) leaves[i] = {0, 500, 3};  // full long before the others
  }
  return leaves;
}

TEST(TileBudgetTest, TilesRoundTheirLeavesAsOneRunDoes) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const std::vector<LeafBudget> leaves = MixedLeaves(20000, seed);
    std::vector<uint8_t> density(leaves.size());
    for (size_t i = 0; i < leaves.size(); ++i) {
      density[i] = leaves[i].minimum == 0 ? uint8_t(leaves[i].weight) : 0;
    }
    Rng rng(seed * 31);
    std::vector<size_t> begin = {0};  // tiles of random sizes, some of one leaf
    while (begin.back() < leaves.size()) {
      begin.push_back(std::min(leaves.size(), begin.back() + 1 + rng.Below(3000)));
    }
    const size_t tiles = begin.size() - 1;
    TileKeeper keeper(nullptr, tiles, Cube{});
    BudgetTally tally;
    std::vector<std::span<const uint8_t>> tile_density(tiles);
    for (size_t t = 0; t < tiles; ++t) {
      const auto own = std::span(leaves).subspan(begin[t], begin[t + 1] - begin[t]);
      BudgetTally tile_tally;
      tile_tally.Add(own);
      tally.Add(tile_tally);
      ASSERT_TRUE(keeper.PutBudgets(t, {own.begin(), own.end()}).ok());
      tile_density[t] = std::span(density).subspan(begin[t], own.size());
    }
    for (const uint64_t target :
         {uint64_t{7}, tally.available() / 10, tally.available() / 3, tally.available() - 3,
          tally.available(), tally.available() + 10}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + ", target " + std::to_string(target));
      const std::vector<uint32_t> whole = AllocateBudget(leaves, target);
      uint64_t flat_budget = 0;
      const Result<TileRounding> rounding =
          RoundAcrossTiles(keeper, FindBudgetLevel(tally, target), tile_density, flat_budget);
      ASSERT_TRUE(rounding.ok()) << rounding.status().ToString();
      std::vector<uint32_t> tiled;
      for (size_t t = 0; t < tiles; ++t) {
        const Result<std::vector<uint32_t>> keep = TileKeep(keeper, *rounding, t);
        ASSERT_TRUE(keep.ok());
        tiled.insert(tiled.end(), keep->begin(), keep->end());
      }
      ASSERT_EQ(tiled, whole) << tiles << " tiles";
      uint64_t on_grid = 0;
      for (size_t i = 0; i < leaves.size(); ++i) on_grid += density[i] ? whole[i] : 0;
      EXPECT_EQ(flat_budget, on_grid);
    }
  }
}

}  // namespace
}  // namespace pcm::simplify_internal
