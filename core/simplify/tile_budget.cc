#include "core/simplify/tile_budget.h"

#include <algorithm>

namespace pcm::simplify_internal {
namespace {

LeafBudget BudgetOf(const LeafSummary& s, uint32_t available, const KeepCounts& keep) {
  if (s.merged_into != kNone) return LeafBudget{0, 0, 1};
  switch (s.acts_as) {
    case LeafClass::kCrease:
      return {keep.crease_minimum, available, keep.feature_weight};
    case LeafClass::kCorner:
      return {keep.corner_minimum, available, keep.feature_weight};
    default:
      return {0, available, static_cast<float>(s.flat_weight)};
  }
}

uint64_t GridShare(std::span<const uint32_t> keep, std::span<const uint8_t> density) {
  uint64_t sum = 0;
  for (size_t i = 0; i < keep.size(); ++i) sum += density[i] ? keep[i] : 0;
  return sum;
}

}  // namespace

std::vector<LeafBudget> BudgetsOf(std::span<const LeafSummary> summaries,
                                  std::span<const Leaf> leaves, const KeepCounts& keep) {
  std::vector<LeafBudget> budgets(summaries.size());
  for (size_t i = 0; i < summaries.size(); ++i) {
    budgets[i] = BudgetOf(summaries[i], leaves[i].count, keep);
  }
  for (size_t i = 0; i < summaries.size(); ++i) {  // the tile's merged leaves' points
    const uint32_t target = summaries[i].merged_into;
    if (target != kNone && target != kElsewhere) budgets[target].available += leaves[i].count;
  }
  return budgets;
}

Result<std::vector<uint32_t>> TileKeep(const TileKeeper& keeper, const TileRounding& rounding,
                                       size_t t) {
  PCM_ASSIGN_OR_RETURN(const std::vector<LeafBudget> budgets, keeper.Budgets(t));
  RoundingCarry carry = rounding.carry_at[t];
  std::vector<uint32_t> keep = RoundShares(budgets, rounding.level, carry);
  TopUp(budgets, keep, rounding.top_up[t]);
  return keep;
}

Result<TileRounding> RoundAcrossTiles(const TileKeeper& keeper, const BudgetLevel& level,
                                      std::span<const std::span<const uint8_t>> density,
                                      uint64_t& flat_budget) {
  const size_t n = density.size();
  TileRounding out;
  out.level = level;
  out.carry_at.resize(n);
  out.top_up.assign(n, 0);
  std::vector<uint64_t> room(n);
  RoundingCarry carry;
  flat_budget = 0;
  for (size_t t = 0; t < n; ++t) {
    PCM_ASSIGN_OR_RETURN(const std::vector<LeafBudget> budgets, keeper.Budgets(t));
    out.carry_at[t] = carry;
    const std::vector<uint32_t> keep = RoundShares(budgets, level, carry);
    room[t] = LeavesWithRoom(budgets, keep);
    flat_budget += GridShare(keep, density[t]);
  }
  uint64_t short_by = level.target - std::min(level.target, carry.kept);
  for (size_t t = 0; t < n && short_by > 0; ++t) {
    out.top_up[t] = std::min(room[t], short_by);
    short_by -= out.top_up[t];
    if (out.top_up[t] == 0) continue;
    // The grid's share of the points given.
    PCM_ASSIGN_OR_RETURN(const std::vector<LeafBudget> budgets, keeper.Budgets(t));
    RoundingCarry at = out.carry_at[t];
    std::vector<uint32_t> keep = RoundShares(budgets, level, at);
    const uint64_t before = GridShare(keep, density[t]);
    TopUp(budgets, keep, out.top_up[t]);
    flat_budget += GridShare(keep, density[t]) - before;
  }
  return out;
}

}  // namespace pcm::simplify_internal
