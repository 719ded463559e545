// Reaching the requested rate (docs/algorithms.md §3, "treat it as a budget"): every leaf has a
// minimum and a weight by feature and flatness, and the target is spread over the leaves so
// that the total is met exactly.
//
// The leaves may be split into runs (the tiles of a tiled job) that are never in memory together:
// the level is searched on a tally of the leaves' budgets by value, and the rounding carries from
// one run to the next, so the result does not depend on the split.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm {

struct LeafBudget {
  uint32_t minimum = 0;    // kept first, when the target is very low (e.g. a crease's line)
  uint32_t available = 0;  // points the leaf can give
  // Density relative to a flat leaf: the leaf keeps weight × (the common fraction) of its points.
  // ≥ 1. Feature leaves and curved flat leaves (thesis §4.4.3) weigh more.
  float weight = 1;
};

// How many leaves have each budget: whole numbers, the same however the leaves were split.
class BudgetTally {
 public:
  void Add(std::span<const LeafBudget> leaves);
  void Add(const LeafBudget& leaf, int64_t times = 1);  // times < 0 takes leaves away again
  void Add(const BudgetTally& other);
  uint64_t available() const { return available_; }
  // (budget, leaves) in a fixed order of the budgets.
  std::vector<std::pair<LeafBudget, uint64_t>> Entries() const;

 private:
  struct Key {
    uint32_t minimum, available, weight_bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  std::unordered_map<Key, int64_t, KeyHash> leaves_;
  uint64_t available_ = 0;
};

// The level at which the leaves together keep `target` points (at most all they have).
struct BudgetLevel {
  double level = 0;
  double scale = 1;  // brings the leaves' shares at `level` to exactly `target`
  uint64_t target = 0;
};
BudgetLevel FindBudgetLevel(const BudgetTally& tally, uint64_t target);

// The cumulative rounding of the shares from the leaves before a run: leaf i keeps
// round(prefix_i) - round(prefix_i-1), never more than it has.
struct RoundingCarry {
  double prefix = 0;
  uint64_t kept = 0;
};
// The points each leaf of a run keeps; `carry` goes on to the next run.
std::vector<uint32_t> RoundShares(std::span<const LeafBudget> leaves, const BudgetLevel& level,
                                  RoundingCarry& carry);
// Leaves that can keep one more point than RoundShares gave them.
uint64_t LeavesWithRoom(std::span<const LeafBudget> leaves, std::span<const uint32_t> keep);
// Rounding and full leaves can leave the total a point or two short of the target: one more to
// each of the first `points` leaves with room. Returns how many it gave.
uint64_t TopUp(std::span<const LeafBudget> leaves, std::span<uint32_t> keep, uint64_t points);

// All of the above over one run: points to keep per leaf, summing to exactly
// min(target, Σ available). Monotone: a larger target never keeps fewer points in a leaf.
// Minimums come first; then every leaf keeps the same fraction of its points times its weight.
// Fractions are rounded cumulatively in leaf order (at a quarter point a leaf, every fourth leaf
// keeps one). Deterministic.
std::vector<uint32_t> AllocateBudget(std::span<const LeafBudget> leaves, uint64_t target);

}  // namespace pcm
