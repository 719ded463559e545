// Reaching the requested rate (ALGORITHMS.md §3, "treat it as a budget"): every leaf has a
// minimum and a weight by feature and flatness, and the target is spread over the leaves so
// that the total is met exactly.
#pragma once

#include <cstdint>
#include <span>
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

// Points to keep per leaf, summing to exactly min(target, Σ available). Monotone: a larger
// target never keeps fewer points in a leaf. Minimums come first; then every leaf keeps the
// same fraction of its points times its weight. Fractions are rounded cumulatively in leaf order
// (at a quarter point a leaf, every fourth leaf keeps one). Deterministic, O(leaves · a dozen).
std::vector<uint32_t> AllocateBudget(std::span<const LeafBudget> leaves, uint64_t target);

}  // namespace pcm
