#include "core/simplify/budget.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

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

double Total(std::span<const LeafBudget> leaves, double t) {
  double sum = 0;
  for (const LeafBudget& b : leaves) sum += Share(b, t);
  return sum;
}

// Gives a group's `group_keep` points to its leaves (order positions [begin, end)): each leaf
// its whole points first, then the leftover one at a time to the leaf farthest from the leaves
// already keeping points, so a group's few points spread over it. Returns the points given.
template <typename At>
uint64_t SpreadInGroup(std::span<const LeafBudget> leaves, double t, double factor,
                       uint64_t group_keep, size_t begin, size_t end, At at,
                       std::span<const Vec3f> centroids, std::vector<uint32_t>& keep) {
  uint64_t given = 0;
  std::vector<size_t> open;  // leaves that can take one more point
  std::vector<float> distance;
  for (size_t n = begin; n < end; ++n) {
    const size_t i = at(n);
    const double share = Share(leaves[i], t) * factor;
    keep[i] = static_cast<uint32_t>(std::min<double>(std::floor(share), leaves[i].available));
    given += keep[i];
    if (share > keep[i] && keep[i] < leaves[i].available) open.push_back(i);
  }
  given = std::min(given, group_keep);
  distance.assign(open.size(), std::numeric_limits<float>::infinity());
  auto absorb = [&](const Vec3f& c) {
    for (size_t k = 0; k < open.size(); ++k) {
      distance[k] = std::min(distance[k], (centroids[open[k]] - c).squaredNorm());
    }
  };
  Vec3f mean = Vec3f::Zero();
  for (size_t n = begin; n < end; ++n) {
    const size_t i = at(n);
    if (keep[i] > 0) absorb(centroids[i]);
    mean += centroids[i];
  }
  mean /= static_cast<float>(end - begin);
  while (given < group_keep && !open.empty()) {
    size_t best = 0;
    for (size_t k = 1; k < open.size(); ++k) {
      const bool farther = distance[k] > distance[best];
      const bool tie_nearer_mean =
          distance[k] == distance[best] &&
          (centroids[open[k]] - mean).squaredNorm() < (centroids[open[best]] - mean).squaredNorm();
      if (farther || tie_nearer_mean) best = k;
    }
    const size_t i = open[best];
    ++keep[i];
    ++given;
    absorb(centroids[i]);
    open.erase(open.begin() + static_cast<std::ptrdiff_t>(best));
    distance.erase(distance.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return given;
}

}  // namespace

std::vector<uint32_t> AllocateBudget(std::span<const LeafBudget> leaves, uint64_t target,
                                     std::span<const uint32_t> order,
                                     std::span<const uint64_t> groups,
                                     std::span<const Vec3f> centroids) {
  uint64_t available = 0;
  for (const LeafBudget& b : leaves) available += b.available;
  target = std::min(target, available);
  std::vector<uint32_t> keep(leaves.size(), 0);
  if (target == 0) return keep;
  // Bisection on the level t: Total is continuous and non-decreasing, Total(2) = available.
  double lo = 0, hi = 2;
  for (int it = 0; it < 64 && hi - lo > 0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (Total(leaves, mid) < static_cast<double>(target)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double scale = static_cast<double>(target) / std::max(Total(leaves, hi), 1e-300);
  auto at = [&](size_t n) { return order.empty() ? n : static_cast<size_t>(order[n]); };
  auto group = [&](size_t i) { return groups.empty() ? static_cast<uint64_t>(i) : groups[i]; };
  // Two-level cumulative rounding, so the sum is exact: groups get round(prefix_g) -
  // round(prefix_{g-1}) points, then each group's points go to its leaves the same way.
  double group_prefix = 0;
  uint64_t groups_rounded = 0, kept = 0;
  for (size_t begin = 0; begin < leaves.size();) {
    size_t end = begin;
    double sum = 0;
    while (end < leaves.size() && group(at(end)) == group(at(begin))) {
      sum += Share(leaves[at(end)], hi) * scale;
      ++end;
    }
    group_prefix += sum;
    const uint64_t rounded =
        std::min<uint64_t>(static_cast<uint64_t>(std::llround(group_prefix)), target);
    const uint64_t group_keep = rounded > groups_rounded ? rounded - groups_rounded : 0;
    groups_rounded = std::max(groups_rounded, rounded);
    const double factor = sum > 0 ? static_cast<double>(group_keep) / sum : 0;
    uint64_t given = 0;
    if (centroids.empty()) {
      double prefix = 0;
      for (size_t n = begin; n < end; ++n) {
        const size_t i = at(n);
        prefix += Share(leaves[i], hi) * scale * factor;
        const uint64_t r =
            std::min<uint64_t>(static_cast<uint64_t>(std::llround(prefix)), group_keep);
        keep[i] = static_cast<uint32_t>(
            std::min<uint64_t>(r > given ? r - given : 0, leaves[i].available));
        given += keep[i];
      }
    } else {
      given =
          SpreadInGroup(leaves, hi, scale * factor, group_keep, begin, end, at, centroids, keep);
    }
    kept += given;
    begin = end;
  }
  // Floating-point drift and full leaves can leave the total a point or two short.
  for (size_t n = 0; kept < target && n < leaves.size(); ++n) {
    const size_t i = at(n);
    if (keep[i] < leaves[i].available) {
      ++keep[i];
      ++kept;
    }
  }
  return keep;
}

}  // namespace pcm
