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

// What a tiled job does (SimplifyTiled): the level from tallies added run by run, the rounding
// carried from run to run, and the points left short given to the first runs with room.
std::vector<uint32_t> AllocateInRuns(const std::vector<LeafBudget>& leaves,
                                     const std::vector<size_t>& run_begin, uint64_t target) {
  BudgetTally tally;
  for (size_t r = 0; r + 1 < run_begin.size(); ++r) {
    BudgetTally run;
    run.Add(std::span(leaves).subspan(run_begin[r], run_begin[r + 1] - run_begin[r]));
    tally.Add(run);
  }
  const BudgetLevel level = FindBudgetLevel(tally, target);
  std::vector<RoundingCarry> carry_at;
  std::vector<uint64_t> room;
  RoundingCarry carry;
  for (size_t r = 0; r + 1 < run_begin.size(); ++r) {
    const auto run = std::span(leaves).subspan(run_begin[r], run_begin[r + 1] - run_begin[r]);
    carry_at.push_back(carry);
    room.push_back(LeavesWithRoom(run, RoundShares(run, level, carry)));
  }
  uint64_t short_by = level.target - std::min(level.target, carry.kept);
  std::vector<uint32_t> keep;
  for (size_t r = 0; r + 1 < run_begin.size(); ++r) {
    const auto run = std::span(leaves).subspan(run_begin[r], run_begin[r + 1] - run_begin[r]);
    std::vector<uint32_t> run_keep = RoundShares(run, level, carry_at[r]);
    short_by -= TopUp(run, run_keep, std::min(room[r], short_by));
    keep.insert(keep.end(), run_keep.begin(), run_keep.end());
  }
  return keep;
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

TEST(BudgetTest, LeavesSplitIntoRunsKeepWhatTheyKeepTogether) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    std::vector<LeafBudget> leaves = RandomLeaves(20000, seed);
    // Some leaves with far more points than the rest, which fill first at high targets.
    for (size_t i = 0; i < leaves.size(); i += 97) leaves[i] = {0, 500, 3};
    uint64_t available = 0;
    for (const auto& b : leaves) available += b.available;
    Rng rng(seed);
    std::vector<size_t> run_begin = {0};
    while (run_begin.back() < leaves.size()) {
      run_begin.push_back(std::min(leaves.size(), run_begin.back() + 1 + rng.Below(3000)));
    }
    for (uint64_t target : {uint64_t{7}, available / 10, available / 3, available * 9 / 10,
                            available - 3, available}) {
      const auto whole = AllocateBudget(leaves, target);
      EXPECT_EQ(Sum(whole), std::min(target, available));
      EXPECT_EQ(AllocateInRuns(leaves, run_begin, target), whole)
          << "seed " << seed << ", target " << target << ", " << run_begin.size() - 1 << " runs";
    }
  }
}

}  // namespace
}  // namespace pcm
