// Internal helper of core/compare: deterministic parallel loops over points.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/geometry/point_batch.h"

namespace pcm::compare_internal {

// Calls body(i) for every i in [0, n), in parallel with TBB. Bodies write only to their own
// index's output, so results never depend on the schedule; sums over those outputs are then
// taken in index order by the caller.
template <typename Body>
void ForEachIndex(size_t n, size_t grain, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain), [&](const auto& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) body(i);
  });
}

// The indices of `points` in Morton order of their cells on a 2^21 grid over their bounding box
// (ties by index), so that queries made in this order touch a search structure coherently: each
// query stays independent, the order only makes them cache-friendly.
std::vector<uint32_t> SpatialOrder(std::span<const Vec3f> points);

// Calls body(i) for every i in [0, n), as ForEachIndex, visiting the indices in `order`.
template <typename Body>
void ForEachIndexIn(std::span<const uint32_t> order, size_t grain, const Body& body) {
  ForEachIndex(order.size(), grain, [&](size_t k) { body(order[k]); });
}

}  // namespace pcm::compare_internal
