#include "core/simplify/budget.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace pcm {
namespace {

// The share of leaf `b` at budget level t in [0, 2]: its minimum over [0, 1]; then, over
// [1, 2], the same fraction (t - 1) of every leaf's points times its weight, never below its
// minimum nor above what it has. A common fraction keeps the thinning even in space however the
// octree sized its leaves.
double Share(const LeafBudget& b, double t) {
  const double available = b.available;
  const double minimum = std::min<double>(b.minimum, available);
  if (t <= 1) return t * minimum;
  return std::clamp((t - 1) * b.weight * available, minimum, available);
}

double Total(std::span<const std::pair<LeafBudget, uint64_t>> entries, double t) {
  double sum = 0;
  for (const auto& [budget, leaves] : entries) sum += Share(budget, t) * double(leaves);
  return sum;
}

// The level search stops within a thousandth of a point of the target, or when the bracket is
// narrower than any point's share can tell.
constexpr double kLevelTolerance = 1e-3;
constexpr double kLevelWidth = 0x1p-47;

}  // namespace

size_t BudgetTally::KeyHash::operator()(const Key& k) const {
  uint64_t h = (uint64_t{k.available} << 32 | k.weight_bits) * 0x9e3779b97f4a7c15ull;
  h ^= (h >> 29) ^ (uint64_t{k.minimum} * 0xbf58476d1ce4e5b9ull);
  return static_cast<size_t>(h ^ (h >> 32));
}

void BudgetTally::Add(std::span<const LeafBudget> leaves) {
  for (const LeafBudget& b : leaves) Add(b);
}

void BudgetTally::Add(const LeafBudget& b, int64_t times) {
  leaves_[Key{b.minimum, b.available, std::bit_cast<uint32_t>(b.weight)}] += times;
  available_ += static_cast<uint64_t>(times * int64_t{b.available});
}

void BudgetTally::Add(const BudgetTally& other) {
  for (const auto& [key, leaves] : other.leaves_) leaves_[key] += leaves;
  available_ += other.available_;
}

std::vector<std::pair<LeafBudget, uint64_t>> BudgetTally::Entries() const {
  std::vector<std::pair<Key, int64_t>> sorted(leaves_.begin(), leaves_.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& x, const auto& y) {
    const Key& a = x.first;
    const Key& b = y.first;
    if (a.minimum != b.minimum) return a.minimum < b.minimum;
    if (a.available != b.available) return a.available < b.available;
    return a.weight_bits < b.weight_bits;
  });
  std::vector<std::pair<LeafBudget, uint64_t>> out;
  for (const auto& [key, leaves] : sorted) {
    if (leaves <= 0) continue;
    out.push_back({LeafBudget{key.minimum, key.available, std::bit_cast<float>(key.weight_bits)},
                   static_cast<uint64_t>(leaves)});
  }
  return out;
}

BudgetLevel FindBudgetLevel(const BudgetTally& tally, uint64_t target) {
  BudgetLevel out;
  out.target = std::min(target, tally.available());
  if (out.target == 0) return out;
  const std::vector<std::pair<LeafBudget, uint64_t>> entries = tally.Entries();
  // Total is continuous, non-decreasing and piecewise linear in the level, Total(2) = available:
  // regula falsi with the Illinois step (halving the weight of an end that stays) brackets the
  // target in a dozen sums.
  const double wanted = static_cast<double>(out.target);
  double lo = 0, hi = 2;
  double excess_lo = -wanted, excess_hi = Total(entries, hi) - wanted;  // Illinois-weighted
  double true_excess_hi = excess_hi;
  int kept_end = 0;  // -1: lo moved last, +1: hi moved last
  for (int it = 0; it < 64 && true_excess_hi > kLevelTolerance && hi - lo > kLevelWidth; ++it) {
    double mid = (lo * excess_hi - hi * excess_lo) / (excess_hi - excess_lo);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    const double excess = Total(entries, mid) - wanted;
    if (excess < 0) {
      lo = mid, excess_lo = excess;
      if (kept_end == -1) excess_hi *= 0.5;
      kept_end = -1;
    } else {
      hi = mid, excess_hi = true_excess_hi = excess;
      if (kept_end == 1) excess_lo *= 0.5;
      kept_end = 1;
    }
  }
  out.level = hi;
  out.scale = wanted / std::max(true_excess_hi + wanted, 1e-300);
  return out;
}

std::vector<uint32_t> RoundShares(std::span<const LeafBudget> leaves, const BudgetLevel& level,
                                  RoundingCarry& carry) {
  std::vector<uint32_t> keep(leaves.size(), 0);
  if (level.target == 0) return keep;
  for (size_t i = 0; i < leaves.size(); ++i) {
    carry.prefix += Share(leaves[i], level.level) * level.scale;
    const uint64_t rounded =
        std::min<uint64_t>(static_cast<uint64_t>(std::llround(carry.prefix)), level.target);
    keep[i] = static_cast<uint32_t>(
        std::min<uint64_t>(rounded > carry.kept ? rounded - carry.kept : 0, leaves[i].available));
    carry.kept += keep[i];
  }
  return keep;
}

uint64_t LeavesWithRoom(std::span<const LeafBudget> leaves, std::span<const uint32_t> keep) {
  uint64_t n = 0;
  for (size_t i = 0; i < leaves.size(); ++i) n += keep[i] < leaves[i].available;
  return n;
}

uint64_t TopUp(std::span<const LeafBudget> leaves, std::span<uint32_t> keep, uint64_t points) {
  uint64_t given = 0;
  for (size_t i = 0; given < points && i < leaves.size(); ++i) {
    if (keep[i] < leaves[i].available) ++keep[i], ++given;
  }
  return given;
}

std::vector<uint32_t> AllocateBudget(std::span<const LeafBudget> leaves, uint64_t target) {
  BudgetTally tally;
  tally.Add(leaves);
  const BudgetLevel level = FindBudgetLevel(tally, target);
  RoundingCarry carry;
  std::vector<uint32_t> keep = RoundShares(leaves, level, carry);
  TopUp(leaves, keep, level.target - std::min(level.target, carry.kept));
  return keep;
}

}  // namespace pcm
