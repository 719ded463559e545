#include "core/compare/refined_compare.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/compare/leaf_measures.h"
#include "core/compare/parallel.h"
#include "core/geometry/box.h"

namespace pcm {
namespace {

using compare_internal::ForEachIndex;

constexpr int64_t kOutside = -1;

// The test cloud mapped onto the original's box, axis by axis, in double: p' = c_o + (p − c_t) s.
// Identity (bit for bit) when the boxes already agree.
std::vector<Vec3f> ScaledOnto(std::span<const Vec3f> test, const Box3f& from, const Box3f& onto,
                              bool scale, RefinedReport& report) {
  const Vec3d from_extent = from.max.cast<double>() - from.min.cast<double>();
  const Vec3d onto_extent = onto.max.cast<double>() - onto.min.cast<double>();
  for (int k = 0; k < 3; ++k) {
    report.shrink[k] = onto_extent[k] > 0 ? from_extent[k] / onto_extent[k] - 1 : 0;
    report.scale[k] = scale && from_extent[k] > 0 ? onto_extent[k] / from_extent[k] : 1;
  }
  std::vector<Vec3f> out(test.begin(), test.end());
  if (!scale) return out;
  const Vec3d from_centre = 0.5 * (from.min.cast<double>() + from.max.cast<double>());
  const Vec3d onto_centre = 0.5 * (onto.min.cast<double>() + onto.max.cast<double>());
  ForEachIndex(out.size(), 4096, [&](size_t i) {
    const Vec3d p = onto_centre + (test[i].cast<double>() - from_centre).cwiseProduct(report.scale);
    out[i] = p.cast<float>();
  });
  return out;
}

// The original's points as the octree ordered them, grouped by leaf.
LeafPointSets OriginalSets(const PointBatch& ordered, const Octree& octree) {
  LeafPointSets sets;
  sets.positions.assign(ordered.positions().begin(), ordered.positions().end());
  sets.offsets.reserve(octree.leaves().size() + 1);
  for (const Leaf& leaf : octree.leaves()) sets.offsets.push_back(leaf.begin);
  sets.offsets.push_back(ordered.size());
  SortWithinLeaves(sets);
  return sets;
}

// The test points grouped by the original's leaves: a counting sort by the leaf containing each
// point's finest cell; points in space the original leaves empty are counted and dropped.
LeafPointSets TestSets(std::span<const Vec3f> test, const Octree& octree, uint64_t& outside) {
  std::vector<int64_t> leaf_of(test.size());
  ForEachIndex(test.size(), 1024, [&](size_t i) {
    const Cell cell = octree.root().CellOf(test[i], kMaxOctreeDepth);
    leaf_of[i] = octree.FindLeafContaining(NodeKey::FromCell(kMaxOctreeDepth, cell));
  });
  const size_t leaves = octree.leaves().size();
  LeafPointSets sets;
  sets.offsets.assign(leaves + 1, 0);
  outside = 0;
  for (int64_t l : leaf_of) {
    if (l == kOutside) {
      ++outside;
    } else {
      ++sets.offsets[static_cast<size_t>(l) + 1];
    }
  }
  for (size_t i = 0; i < leaves; ++i) sets.offsets[i + 1] += sets.offsets[i];
  sets.positions.resize(sets.offsets[leaves]);
  std::vector<uint64_t> fill(sets.offsets.begin(), sets.offsets.end() - 1);
  for (size_t i = 0; i < test.size(); ++i) {
    if (leaf_of[i] != kOutside) sets.positions[fill[static_cast<size_t>(leaf_of[i])]++] = test[i];
  }
  SortWithinLeaves(sets);
  return sets;
}

// Sums of one accuracy figure, in leaf order.
struct AccuracySums {
  AccuracyAggregate a;
  double sum_x = 0, sum_x_sq = 0;

  void Add(double raw, double x) {
    ++a.measured;
    a.accumulated += raw;
    sum_x += x;
    sum_x_sq += x * x;
    a.max = std::max(a.max, x);
  }
  AccuracyAggregate Finish() const {
    AccuracyAggregate out = a;
    if (out.measured == 0) return out;
    const double n = static_cast<double>(out.measured);
    out.thesis = std::sqrt(sum_x_sq) / n;
    out.rms = std::sqrt(sum_x_sq / n);
    out.mean = sum_x / n;
    return out;
  }
};

// Bias of an angle: (|t − o|, |t − o| / o), or nothing (NaN) when either is missing.
bool AngleBias(double original, double test, double& raw, double& x) {
  if (!std::isfinite(original) || !std::isfinite(test) || !(original > 0)) return false;
  raw = std::abs(test - original);
  x = raw / original;
  return true;
}

void Tally(std::span<const LeafMeasure> original, std::span<const LeafMeasure> test,
           RefinedReport& report) {
  std::array<AccuracySums, kFeatureCount> sums;
  for (size_t i = 0; i < original.size(); ++i) {
    const LeafMeasure& o = original[i];
    const LeafMeasure& t = test[i];
    const int oc = static_cast<int>(o.leaf_class);
    ++report.original_leaves_by_class[oc];
    report.special_original += o.by_neighbourhood;
    FeatureLossRow& row = report.loss[oc];
    ++row.leaves;
    if (t.points == 0) {
      ++row.vanished;
      continue;
    }
    const int tc = static_cast<int>(t.leaf_class);
    ++report.test_leaves_by_class[tc];
    report.special_test += t.by_neighbourhood;
    ++row.became[tc];
    if (tc != oc) continue;
    double raw = 0, x = 0;
    bool measured = true;
    switch (o.leaf_class) {
      case LeafClass::kFlat:
        raw = x = std::abs(t.l0 - o.l0);
        break;
      case LeafClass::kCrease:
        measured = AngleBias(o.crease_angle, t.crease_angle, raw, x);
        break;
      default:
        measured = AngleBias(o.solid_angle, t.solid_angle, raw, x);
    }
    if (measured) {
      sums[oc].Add(raw, x);
    } else {
      ++sums[oc].a.unmeasured;
    }
  }
  report.flat = sums[0].Finish();
  report.crease = sums[1].Finish();
  report.corner = sums[2].Finish();
  const AccuracyAggregate* by_class[kFeatureCount] = {&report.flat, &report.crease, &report.corner};
  for (int c = 0; c < kFeatureCount; ++c) {
    report.missed[c] = static_cast<int64_t>(report.original_leaves_by_class[c]) -
                       static_cast<int64_t>(report.test_leaves_by_class[c]);
    report.share[c] = static_cast<double>(report.original_leaves_by_class[c]) / report.leaves;
    report.total_thesis += report.share[c] * by_class[c]->thesis;
    report.total_rms += report.share[c] * by_class[c]->rms;
  }
}

}  // namespace

Status ValidateRefinedCompareOptions(const RefinedCompareOptions& options) {
  PCM_RETURN_IF_ERROR(ValidateOctreeOptions(options.octree));
  return ValidateClassifyOptions(options.classify);
}

Result<RefinedReport> CompareRefined(std::span<const Vec3f> original, std::span<const Vec3f> test,
                                     const RefinedCompareOptions& options) {
  PCM_RETURN_IF_ERROR(ValidateRefinedCompareOptions(options));
  if (original.empty()) return InvalidArgumentError("the original cloud has no points");
  if (test.empty()) return InvalidArgumentError("the test cloud has no points");
  RefinedReport report;
  report.original_points = original.size();
  report.test_points = test.size();

  PointBatch ordered;
  ordered.Reserve(original.size());
  for (const Vec3f& p : original) ordered.Append(p);
  const Octree octree = Octree::Build(ordered, options.octree);
  report.leaves = octree.leaves().size();

  const std::vector<Vec3f> scaled = ScaledOnto(test, BoundingBox(test), BoundingBox(original),
                                               options.scale_to_reference, report);
  const LeafPointSets original_sets = OriginalSets(ordered, octree);
  const LeafPointSets test_sets = TestSets(scaled, octree, report.test_points_outside);

  const auto original_measures =
      MeasureLeaves(original_sets, octree, options.classify, options.seed);
  const auto test_measures = MeasureLeaves(test_sets, octree, options.classify, options.seed);
  Tally(original_measures, test_measures, report);
  return report;
}

}  // namespace pcm
