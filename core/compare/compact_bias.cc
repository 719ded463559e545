#include "core/compare/compact_bias.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include "core/compare/parallel.h"

namespace pcm {
namespace {

constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

// ξ̄ of compact point p′ against its cluster (§6.1.3), or NaN when the cluster has zero radius.
double NormalisedBias(const Vec3f& compact_point, std::span<const Vec3f> original,
                      const std::vector<Neighbour>& cluster) {
  const Vec3d p = compact_point.cast<double>();
  Vec3d mean = Vec3d::Zero();
  double sum = 0;
  for (const Neighbour& n : cluster) {
    const Vec3d q = original[n.index].cast<double>();
    mean += q;
    sum += (q - p).norm();
  }
  mean /= static_cast<double>(cluster.size());
  double radius_sq = 0;
  for (const Neighbour& n : cluster) {
    radius_sq = std::max(radius_sq, (original[n.index].cast<double>() - mean).squaredNorm());
  }
  if (!(radius_sq > 0)) return kUndefined;
  return sum / (static_cast<double>(cluster.size()) * std::sqrt(radius_sq));
}

struct RowSums {
  uint64_t points = 0;
  uint64_t represented = 0;
  uint64_t measured = 0;
  double bias = 0;

  void Add(uint64_t cell, double xi) {
    ++points;
    represented += cell;
    if (std::isnan(xi)) return;
    ++measured;
    bias += xi;
  }
  CompactClassRow Row() const {
    CompactClassRow row;
    row.points = points;
    row.capacity = points == 0 ? 0.0 : static_cast<double>(represented) / points;
    row.delta = measured == 0 ? 0.0 : bias / measured;
    row.degenerate = points - measured;
    return row;
  }
};

}  // namespace

CompactReport CompareCompact(const PointKdTree& original_tree, std::span<const Vec3f> original,
                             const PointBatch& compact, const NearestMatch& original_to_compact) {
  const size_t m = original.size(), n = compact.size();
  assert(n > 0 && n < m);
  assert(original_to_compact.index.size() == m);
  CompactReport report;
  report.original_points = m;
  report.compact_points = n;
  report.rate = static_cast<double>(n) / m;
  report.capacity = static_cast<double>(m) / n;
  report.cluster_size = static_cast<uint32_t>((m + n - 1) / n);  // ⌈m / n⌉ in integers

  std::vector<uint64_t> cells(n, 0);  // original points each compact point is nearest to
  for (uint32_t j : original_to_compact.index) ++cells[j];

  std::vector<double> xi(n);
  const auto positions = compact.positions();
  const std::vector<uint32_t> order = compare_internal::SpatialOrder(positions);
  compare_internal::ForEachIndexIn(order, 64, [&](size_t i) {
    const auto cluster = original_tree.Nearest(positions[i], report.cluster_size);
    xi[i] = NormalisedBias(positions[i], original, cluster);
  });

  RowSums all;
  std::array<RowSums, kFeatureCount> by_feature;
  report.has_features = compact.has_features();
  for (size_t i = 0; i < n; ++i) {
    all.Add(cells[i], xi[i]);
    const int f = report.has_features ? static_cast<int>(compact.features()[i]) : kFeatureCount;
    if (f < kFeatureCount) by_feature[f].Add(cells[i], xi[i]);  // unknown tags: overall only
  }
  report.overall = all.Row();
  if (report.has_features) {
    for (int f = 0; f < kFeatureCount; ++f) report.by_feature[f] = by_feature[f].Row();
  }
  return report;
}

}  // namespace pcm
