#include "core/compare/cloud_distances.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/compare/parallel.h"
#include "core/features/pca.h"

namespace pcm {
namespace {

using compare_internal::ForEachIndex;

constexpr size_t kGrain = 1024;

}  // namespace

DirectedDistances SummariseSquared(std::span<const double> distance_sq) {
  DirectedDistances d;
  if (distance_sq.empty()) return d;
  double sum = 0, sum_sq = 0, max_sq = 0;
  for (double v : distance_sq) {
    sum += std::sqrt(v);
    sum_sq += v;
    max_sq = std::max(max_sq, v);
  }
  const double n = static_cast<double>(distance_sq.size());
  d.mean = sum / n;
  d.rms = std::sqrt(sum_sq / n);
  d.max = std::sqrt(max_sq);
  return d;
}

namespace {

double Mean(std::span<const double> values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

DirectedDistances Scaled(const DirectedDistances& d, double s) {
  return {d.mean * s, d.rms * s, d.max * s};
}

bool UsableNormal(const Vec3f& n) { return n.allFinite() && n.squaredNorm() > 1e-20f; }

// Squared point-to-plane error of `from` against the plane through `on` with unit `normal`.
double PlaneErrorSq(const Vec3f& from, const Vec3f& on, const Vec3f& normal) {
  const double e = (from.cast<double>() - on.cast<double>()).dot(normal.cast<double>());
  return e * e;
}

}  // namespace

NearestMatch MatchNearest(const PointKdTree& targets, std::span<const Vec3f> target_points,
                          std::span<const Vec3f> queries) {
  assert(targets.size() == target_points.size() && targets.size() > 0);
  NearestMatch match;
  match.index.resize(queries.size());
  match.distance_sq.resize(queries.size());
  const std::vector<uint32_t> order = compare_internal::SpatialOrder(queries);
  compare_internal::ForEachIndexIn(order, kGrain, [&](size_t i) {
    const uint32_t j = targets.Nearest(queries[i]).index;
    match.index[i] = j;
    match.distance_sq[i] =
        (queries[i].cast<double>() - target_points[j].cast<double>()).squaredNorm();
  });
  return match;
}

std::vector<Vec3f> ReferenceNormals(const PointKdTree& tree, std::span<const Vec3f> points,
                                    std::span<const Vec3f> normals, int neighbours,
                                    uint64_t& estimated) {
  assert(neighbours >= 3);
  assert(normals.empty() || normals.size() == points.size());
  std::vector<Vec3f> out(points.size());
  std::vector<uint8_t> was_estimated(points.size(), 0);
  const std::vector<uint32_t> order = compare_internal::SpatialOrder(points);
  compare_internal::ForEachIndexIn(order, 256, [&](size_t i) {
    if (!normals.empty() && UsableNormal(normals[i])) {
      out[i] = normals[i].normalized();
      return;
    }
    const std::vector<Neighbour> near = tree.Nearest(points[i], static_cast<size_t>(neighbours));
    std::vector<Vec3f> gathered(near.size());
    for (size_t k = 0; k < near.size(); ++k) gathered[k] = points[near[k].index];
    out[i] = AnalyzePoints(gathered).e0().cast<float>();
    was_estimated[i] = 1;
  });
  estimated = 0;
  for (uint8_t e : was_estimated) estimated += e;
  return out;
}

double PsnrDb(double mse, double peak) {
  assert(peak > 0 && mse >= 0);
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(peak * peak / mse);
}

CloudMetrics ComputeCloudMetrics(std::span<const Vec3f> reference, std::span<const Vec3f> test,
                                 std::span<const Vec3f> normals,
                                 const NearestMatch& test_to_reference,
                                 const NearestMatch& reference_to_test, double diagonal) {
  assert(diagonal > 0);
  assert(test_to_reference.index.size() == test.size());
  assert(reference_to_test.index.size() == reference.size());
  assert(normals.size() == reference.size());
  CloudMetrics m;
  m.reference_points = reference.size();
  m.test_points = test.size();
  m.diagonal = diagonal;

  DistanceSummary& raw = m.raw;
  raw.test_to_reference = SummariseSquared(test_to_reference.distance_sq);
  raw.reference_to_test = SummariseSquared(reference_to_test.distance_sq);
  raw.chamfer = 0.5 * (raw.test_to_reference.mean + raw.reference_to_test.mean);
  raw.hausdorff = std::max(raw.test_to_reference.max, raw.reference_to_test.max);

  m.d1.mse_test_to_reference = Mean(test_to_reference.distance_sq);
  m.d1.mse_reference_to_test = Mean(reference_to_test.distance_sq);
  m.d1.mse = std::max(m.d1.mse_test_to_reference, m.d1.mse_reference_to_test);
  m.d1.psnr_db = PsnrDb(m.d1.mse, diagonal);

  std::vector<double> plane_t2r(test.size()), plane_r2t(reference.size());
  ForEachIndex(test.size(), kGrain, [&](size_t i) {
    const uint32_t j = test_to_reference.index[i];
    plane_t2r[i] = PlaneErrorSq(test[i], reference[j], normals[j]);
  });
  ForEachIndex(reference.size(), kGrain, [&](size_t i) {
    plane_r2t[i] = PlaneErrorSq(reference[i], test[reference_to_test.index[i]], normals[i]);
  });
  m.d2.mse_test_to_reference = Mean(plane_t2r);
  m.d2.mse_reference_to_test = Mean(plane_r2t);
  m.d2.mse = std::max(m.d2.mse_test_to_reference, m.d2.mse_reference_to_test);
  m.d2.psnr_db = PsnrDb(m.d2.mse, diagonal);
  raw.plane_rms_test_to_reference = std::sqrt(m.d2.mse_test_to_reference);
  raw.plane_rms_reference_to_test = std::sqrt(m.d2.mse_reference_to_test);

  const double s = 1.0 / diagonal;
  DistanceSummary& n = m.normalised;
  n.test_to_reference = Scaled(raw.test_to_reference, s);
  n.reference_to_test = Scaled(raw.reference_to_test, s);
  n.chamfer = raw.chamfer * s;
  n.hausdorff = raw.hausdorff * s;
  n.plane_rms_test_to_reference = raw.plane_rms_test_to_reference * s;
  n.plane_rms_reference_to_test = raw.plane_rms_reference_to_test * s;
  return m;
}

}  // namespace pcm
