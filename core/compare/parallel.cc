#include "core/compare/parallel.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <tbb/parallel_sort.h>

#include "core/geometry/box.h"
#include "core/octree/node_key.h"

namespace pcm::compare_internal {

std::vector<uint32_t> SpatialOrder(std::span<const Vec3f> points) {
  const Box3f box = BoundingBox(points);
  const Vec3d min = box.min.cast<double>();
  const double extent = std::max(static_cast<double>(box.Extent().maxCoeff()), 1e-30);
  const double scale = ((1u << kMaxOctreeDepth) - 1) / extent;
  std::vector<std::pair<uint64_t, uint32_t>> keyed(points.size());
  ForEachIndex(points.size(), 4096, [&](size_t i) {
    const Vec3d q = (points[i].cast<double>() - min) * scale;
    const auto cell = [&](int k) {
      return static_cast<uint32_t>(std::clamp(q[k], 0.0, 2097151.0));
    };
    const uint64_t code =
        MortonSpread3(cell(0)) << 2 | MortonSpread3(cell(1)) << 1 | MortonSpread3(cell(2));
    keyed[i] = {code, static_cast<uint32_t>(i)};
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());  // keys are distinct: a deterministic order
  std::vector<uint32_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace pcm::compare_internal
