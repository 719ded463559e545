// Compact vs original (docs/algorithms.md §5, thesis §6.1): capacity of representation and the
// normalised bias δ, overall and by feature class of the compact points (Table 12 layout).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "core/compare/cloud_distances.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/point_batch.h"

namespace pcm {

// One row of Table 12: compact points of one class (or all of them).
struct CompactClassRow {
  uint64_t points = 0;
  // Mean number of original points whose nearest compact point is one of these: the thesis's
  // "dynamic capacity of representation" (§6.1.4; its Table 12 columns). Over all compact
  // points it is exactly m / n.
  double capacity = 0;
  // δ: mean of ξ̄ over these points, a fraction (Table 12's "Final Report" prints it as %).
  // ξ̄ = Σ|p_i − p′| / (⌈num⌉ · |p̄ − p_f|) over the ⌈num⌉ original points nearest p′, p̄ their
  // mean, p_f the one farthest from p̄ (§6.1.3). The thesis's δ = (1/n) Σ sqrt(ξ̄²) is that mean.
  double delta = 0;
  // Points left out of δ because their cluster has zero radius (|p̄ − p_f| = 0: duplicates).
  uint64_t degenerate = 0;
};

struct CompactReport {
  uint64_t original_points = 0;  // m
  uint64_t compact_points = 0;   // n
  double rate = 0;               // n / m
  double capacity = 0;           // num = m / n (§6.1.1)
  uint32_t cluster_size = 0;     // ⌈num⌉: original points each compact point is compared with
  CompactClassRow overall;
  // By the compact points' feature tags (flat, crease, corner); all zero when they have none.
  bool has_features = false;
  std::array<CompactClassRow, kFeatureCount> by_feature{};
};

// `original_tree` indexes `original`; `original_to_compact` is MatchNearest of the original into
// the compact cloud (the Chamfer pass computes it anyway). Parallel and deterministic; time
// O(n ⌈num⌉ log m) = O(m log m).
// REQUIRES: 0 < compact.size() < original.size(), original_to_compact.index.size() == m.
CompactReport CompareCompact(const PointKdTree& original_tree, std::span<const Vec3f> original,
                             const PointBatch& compact, const NearestMatch& original_to_compact);

}  // namespace pcm
