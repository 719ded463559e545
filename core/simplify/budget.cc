#include "core/simplify/budget.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <tbb/parallel_for.h>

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

// Leaves a task of Total sums; the chunks' sums are added in order, so the total does not depend
// on the number of threads.
constexpr size_t kChunkLeaves = size_t{1} << 16;

double Total(std::span<const LeafBudget> leaves, double t, std::vector<double>& chunk_sums) {
  const size_t chunks = (leaves.size() + kChunkLeaves - 1) / kChunkLeaves;
  chunk_sums.assign(chunks, 0.0);
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    double sum = 0;
    const size_t end = std::min(leaves.size(), (c + 1) * kChunkLeaves);
    for (size_t i = c * kChunkLeaves; i < end; ++i) sum += Share(leaves[i], t);
    chunk_sums[c] = sum;
  });
  double sum = 0;
  for (const double s : chunk_sums) sum += s;
  return sum;
}

// The level search stops within a thousandth of a point of the target, or when the bracket is
// narrower than any point's share can tell.
constexpr double kLevelTolerance = 1e-3;
constexpr double kLevelWidth = 0x1p-47;

}  // namespace

std::vector<uint32_t> AllocateBudget(std::span<const LeafBudget> leaves, uint64_t target) {
  uint64_t available = 0;
  for (const LeafBudget& b : leaves) available += b.available;
  target = std::min(target, available);
  std::vector<uint32_t> keep(leaves.size(), 0);
  if (target == 0) return keep;
  // The level t where Total meets the target. Total is continuous, non-decreasing and piecewise
  // linear, Total(2) = available: regula falsi with the Illinois step (halving the weight of an
  // end that stays) brackets it in a dozen sums where bisection takes 48.
  double lo = 0, hi = 2;
  std::vector<double> sums;
  const double wanted = static_cast<double>(target);
  double excess_lo = -wanted, excess_hi = Total(leaves, hi, sums) - wanted;  // Illinois-weighted
  double true_excess_hi = excess_hi;
  int kept_end = 0;  // -1: lo moved last, +1: hi moved last
  for (int it = 0; it < 64 && true_excess_hi > kLevelTolerance && hi - lo > kLevelWidth; ++it) {
    double mid = (lo * excess_hi - hi * excess_lo) / (excess_hi - excess_lo);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    const double excess = Total(leaves, mid, sums) - wanted;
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
  const double scale = wanted / std::max(true_excess_hi + wanted, 1e-300);
  // Cumulative rounding, so the sum is exact: leaf i keeps round(prefix_i) - round(prefix_i-1).
  double prefix = 0;
  uint64_t kept = 0;
  for (size_t i = 0; i < leaves.size(); ++i) {
    prefix += Share(leaves[i], hi) * scale;
    const uint64_t rounded =
        std::min<uint64_t>(static_cast<uint64_t>(std::llround(prefix)), target);
    keep[i] = static_cast<uint32_t>(
        std::min<uint64_t>(rounded > kept ? rounded - kept : 0, leaves[i].available));
    kept += keep[i];
  }
  // Floating-point drift and full leaves can leave the total a point or two short.
  for (size_t i = 0; kept < target && i < leaves.size(); ++i) {
    if (keep[i] < leaves[i].available) {
      ++keep[i];
      ++kept;
    }
  }
  return keep;
}

}  // namespace pcm
