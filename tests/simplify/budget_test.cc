#include "core/simplify/budget.h"

#include <numeric>

#include <gtest/gtest.h>

#include "core/base/random.h"

namespace pcm {
namespace {

std::vector<LeafBudget> RandomLeaves(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<LeafBudget> leaves(n);
  for (LeafBudget& b : leaves) {
    b.available = 1 + static_cast<uint32_t>(rng.Below(40));
    switch (rng.Below(3)) {
      case 0:
        b = {0, b.available, 1.0f + rng.Below(3)};
        break;
      case 1:
        b = {2, b.available, 2};
        break;
      default:
        b = {1, b.available, 2};
        break;
    }
  }
  return leaves;
}

uint64_t Sum(const std::vector<uint32_t>& v) {
  return std::accumulate(v.begin(), v.end(), uint64_t{0});
}

TEST(BudgetTest, MeetsEveryTargetExactlyWithinWhatLeavesHave) {
  const auto leaves = RandomLeaves(5000, 42);
  uint64_t available = 0;
  for (const auto& b : leaves) available += b.available;
  std::vector<uint32_t> previous(leaves.size(), 0);
  for (uint64_t target : {uint64_t{1}, uint64_t{10}, uint64_t{999}, uint64_t{5000}, uint64_t{12345},
                          available / 2, available - 1, available, available + 100}) {
    const auto keep = AllocateBudget(leaves, target);
    EXPECT_EQ(Sum(keep), std::min(target, available)) << "target " << target;
    for (size_t i = 0; i < leaves.size(); ++i) ASSERT_LE(keep[i], leaves[i].available);
  }
}

TEST(BudgetTest, MinimumsComeFirstThenACommonFractionByWeight) {
  std::vector<LeafBudget> leaves = {{1, 20, 2}, {0, 20, 1}, {0, 20, 1}, {2, 20, 2}};
  EXPECT_EQ(AllocateBudget(leaves, 3), (std::vector<uint32_t>{1, 0, 0, 2}));
  // Fraction f: 40 f + 20 f + 20 f + 40 f = 24 at f = 0.2 (the minimums are already below).
  EXPECT_EQ(AllocateBudget(leaves, 24), (std::vector<uint32_t>{8, 4, 4, 8}));
  // Weighted leaves are full at f = 0.5, the others then fill alone.
  EXPECT_EQ(AllocateBudget(leaves, 70), (std::vector<uint32_t>{20, 15, 15, 20}));
  EXPECT_EQ(Sum(AllocateBudget(leaves, 80)), 80u);
}

TEST(BudgetTest, LowTargetsThinFlatLeavesEvenlyInOrder) {
  std::vector<LeafBudget> flat(100, LeafBudget{0, 4, 1});
  const auto keep = AllocateBudget(flat, 25);
  EXPECT_EQ(Sum(keep), 25u);
  for (size_t i = 0; i + 4 <= keep.size(); i += 4) {
    EXPECT_EQ(keep[i] + keep[i + 1] + keep[i + 2] + keep[i + 3], 1u) << "at " << i;
  }
}

TEST(BudgetTest, TopUpGivesOneMoreToTheFirstLeavesWithRoom) {
  const std::vector<LeafBudget> leaves = {{0, 2, 1}, {0, 3, 1}, {0, 1, 1}, {0, 4, 1}, {0, 5, 1}};
  std::vector<uint32_t> keep = {2, 1, 1, 0, 5};
  EXPECT_EQ(LeavesWithRoom(leaves, keep), 2u);
  EXPECT_EQ(TopUp(leaves, keep, 5), 2u);
  EXPECT_EQ(keep, (std::vector<uint32_t>{2, 2, 1, 1, 5}));
  EXPECT_EQ(TopUp(leaves, keep, 1), 1u);
  EXPECT_EQ(keep, (std::vector<uint32_t>{2, 3, 1, 1, 5}));
}

}  // namespace
}  // namespace pcm
