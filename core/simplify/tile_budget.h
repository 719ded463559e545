// The budget (core/simplify/budget.h) of a tiled simplify: each tile's leaves' budgets, and
// their rounding tile after tile in leaf order, as one run over all leaves would round them, with
// no array over all leaves in memory (a tile's budgets wait in the TileKeeper). Private to
// core/simplify.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/simplify/budget.h"
#include "core/simplify/leaf_selection.h"
#include "core/simplify/tile_analysis.h"
#include "core/simplify/tile_keeper.h"

namespace pcm::simplify_internal {

// The budget of each leaf of a tile, with the tile's own merges; other tiles' are added later.
std::vector<LeafBudget> BudgetsOf(std::span<const LeafSummary> summaries,
                                  std::span<const Leaf> leaves, const KeepCounts& keep);

// Where the budget's rounding stands at each tile's first leaf, and the points each tile's leaves
// take of those the rounding left short: what makes a tile's share of the budget (TileKeep).
struct TileRounding {
  BudgetLevel level;
  std::vector<RoundingCarry> carry_at;
  std::vector<uint64_t> top_up;
};

// The points each leaf of tile `t` keeps.
Result<std::vector<uint32_t>> TileKeep(const TileKeeper& keeper, const TileRounding& rounding,
                                       size_t t);

// The rounding of the budget at `level` over all tiles (their budgets in `keeper`); and the flat
// grid's share of it: the points of the leaves with a nonzero `density` (per tile, per leaf).
Result<TileRounding> RoundAcrossTiles(const TileKeeper& keeper, const BudgetLevel& level,
                                      std::span<const std::span<const uint8_t>> density,
                                      uint64_t& flat_budget);

}  // namespace pcm::simplify_internal
