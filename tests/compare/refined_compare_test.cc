#include "core/compare/refined_compare.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/compare/leaf_measures.h"
#include "core/geometry/box.h"
#include "core/simplify/simplify.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

std::vector<Vec3f> Positions(const testing::SampledModel& model) {
  const auto p = model.samples.points.positions();
  return {p.begin(), p.end()};
}

const std::vector<Vec3f>& Fandisk(size_t count, uint64_t seed) {
  static std::map<std::pair<size_t, uint64_t>, std::vector<Vec3f>> cache;
  auto it = cache.find({count, seed});
  if (it == cache.end()) {
    it = cache
             .emplace(std::pair{count, seed},
                      Positions(testing::SampleModel("fandisk.off", count, seed)))
             .first;
  }
  return it->second;
}

void Print(const char* what, const RefinedReport& r) {
  std::printf(
      "%s: %lu leaves (flat %lu crease %lu corner %lu; %lu by neighbourhood), outside %lu\n"
      "  missed flat %ld crease %ld corner %ld; lost flat %lu/%lu, crease %lu/%lu, corner %lu/%lu "
      "(vanished %lu/%lu/%lu)\n"
      "  D_F thesis %.3e rms %.3e (n %lu, sum %.3f); D_C thesis %.3e rms %.3e (n %lu, sum %.3f "
      "rad); D_R thesis %.3e rms %.3e (n %lu, sum %.3f sr)\n"
      "  total thesis %.3f %%, rms %.3f %%; scale %.4f %.4f %.4f\n",
      what, r.leaves, r.original_leaves_by_class[0], r.original_leaves_by_class[1],
      r.original_leaves_by_class[2], r.special_original, r.test_points_outside, r.missed[0],
      r.missed[1], r.missed[2], r.loss[0].lost(0), r.loss[0].leaves, r.loss[1].lost(1),
      r.loss[1].leaves, r.loss[2].lost(2), r.loss[2].leaves, r.loss[0].vanished, r.loss[1].vanished,
      r.loss[2].vanished, r.flat.thesis, r.flat.rms, r.flat.measured, r.flat.accumulated,
      r.crease.thesis, r.crease.rms, r.crease.measured, r.crease.accumulated, r.corner.thesis,
      r.corner.rms, r.corner.measured, r.corner.accumulated, 100 * r.total_thesis,
      100 * r.total_rms, r.scale.x(), r.scale.y(), r.scale.z());
}

TEST(RefinedCompareTest, CloudAgainstItselfLosesNothing) {
  const auto& original = Fandisk(200'000, 7);
  std::vector<Vec3f> test(original.rbegin(), original.rend());  // same points, other order
  auto r = CompareRefined(original, test, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  Print("fandisk vs itself", *r);
  EXPECT_EQ(r->scale, Vec3d::Ones());
  EXPECT_EQ(r->shrink, Vec3d::Zero());
  EXPECT_EQ(r->test_points_outside, 0u);
  for (int c = 0; c < kFeatureCount; ++c) {
    EXPECT_EQ(r->loss[c].lost(c), 0u) << c;
    EXPECT_EQ(r->loss[c].vanished, 0u) << c;
    EXPECT_EQ(r->missed[c], 0) << c;
    EXPECT_EQ(r->original_leaves_by_class[c], r->test_leaves_by_class[c]);
  }
  EXPECT_GT(r->original_leaves_by_class[1], 100u);  // fandisk has creases ...
  EXPECT_GT(r->original_leaves_by_class[2], 0u);    // ... and corners
  for (const AccuracyAggregate* a : {&r->flat, &r->crease, &r->corner}) {
    EXPECT_EQ(a->accumulated, 0);
    EXPECT_EQ(a->rms, 0);
  }
  EXPECT_EQ(r->total_thesis, 0);
  EXPECT_EQ(r->total_rms, 0);
  EXPECT_NEAR(r->share[0] + r->share[1] + r->share[2], 1, 1e-12);
}

// An independent, denser sample of the same surface: what a perfect refinement would give.
TEST(RefinedCompareTest, AnotherDenserSampleOfTheSurfaceIsClose) {
  const auto& original = Fandisk(200'000, 7);
  const auto& test = Fandisk(240'000, 8);
  auto r = CompareRefined(original, test, {});
  ASSERT_TRUE(r.ok());
  Print("fandisk 200k vs another 240k sample", *r);
  // Measured: a few percent of the leaves change class through sampling noise alone, and the
  // weighted totals stay well under the thesis's Table 14 (3.6–9.2 %).
  EXPECT_LT(r->loss[1].lost(1), r->loss[1].leaves / 4);
  EXPECT_LT(std::abs(r->missed[1]), r->loss[1].leaves / 10);
  EXPECT_LT(r->total_thesis, 0.01);
  EXPECT_LT(r->total_rms, 0.25);
  EXPECT_GT(r->crease.measured, r->loss[1].leaves / 2);
  EXPECT_LT(r->test_points_outside, test.size() / 100);
}

TEST(RefinedCompareTest, ShrunkCopyIsScaledBackPerAxis) {
  const auto& original = Fandisk(200'000, 7);
  const Box3f box = BoundingBox(original);
  const Vec3f centre = 0.5f * (box.min + box.max);
  const Vec3f factor(0.97f, 0.99f, 0.95f);
  std::vector<Vec3f> test;
  for (const Vec3f& p : original) test.push_back(centre + (p - centre).cwiseProduct(factor));
  auto scaled = CompareRefined(original, test, {});
  ASSERT_TRUE(scaled.ok());
  Print("fandisk vs a shrunk copy", *scaled);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(scaled->scale[k], 1 / factor[k], 1e-5);
    EXPECT_NEAR(scaled->shrink[k], factor[k] - 1, 1e-5);
  }
  // Scaled back, only points on cell boundaries may move (float rounding).
  for (int c = 0; c < kFeatureCount; ++c) {
    EXPECT_LE(scaled->loss[c].lost(c), scaled->loss[c].leaves / 100 + 1) << c;
  }
  RefinedCompareOptions as_is;
  as_is.scale_to_reference = false;
  auto unscaled = CompareRefined(original, test, as_is);
  ASSERT_TRUE(unscaled.ok());
  Print("fandisk vs a shrunk copy, not scaled", *unscaled);
  EXPECT_EQ(unscaled->scale, Vec3d::Ones());
  EXPECT_GT(unscaled->loss[0].vanished, scaled->loss[0].vanished);
  EXPECT_GT(unscaled->total_rms, scaled->total_rms);
}

// The report from the measures of both clouds, recomputed here: the leaf of each test point by a
// scan of all leaves, and the thesis's aggregates and RMS by their formulas.
TEST(RefinedCompareTest, ReportEqualsBruteForceFromTheLeafMeasures) {
  const auto& original = Fandisk(30'000, 9);
  const auto& test = Fandisk(36'000, 10);
  auto r = CompareRefined(original, test, {});
  ASSERT_TRUE(r.ok());

  PointBatch ordered;
  for (const Vec3f& p : original) ordered.Append(p);
  const Octree octree = Octree::Build(ordered, OctreeOptions{});
  const auto leaves = octree.leaves();
  ASSERT_EQ(leaves.size(), r->leaves);
  LeafPointSets o, t;
  o.positions.assign(ordered.positions().begin(), ordered.positions().end());
  for (const Leaf& l : leaves) o.offsets.push_back(l.begin);
  o.offsets.push_back(ordered.size());
  // The boxes differ a little between two samples: scale as CompareRefined does.
  const Box3f ob = BoundingBox(original), tb = BoundingBox(test);
  std::vector<std::vector<Vec3f>> per_leaf(leaves.size());
  uint64_t outside = 0;
  for (const Vec3f& p : test) {
    Vec3d q;
    for (int k = 0; k < 3; ++k) {
      const double s = (double{ob.max[k]} - ob.min[k]) / (double{tb.max[k]} - tb.min[k]);
      q[k] = 0.5 * (double{ob.min[k]} + ob.max[k]) +
             (p[k] - 0.5 * (double{tb.min[k]} + tb.max[k])) * s;
    }
    const Vec3f pf = q.cast<float>();
    size_t found = leaves.size();
    for (size_t i = 0; i < leaves.size() && found == leaves.size(); ++i) {
      if (octree.root().CellOf(pf, leaves[i].key.level()) == leaves[i].key.cell()) found = i;
    }
    if (found == leaves.size()) {
      ++outside;
    } else {
      per_leaf[found].push_back(pf);
    }
  }
  EXPECT_EQ(outside, r->test_points_outside);
  t.offsets.push_back(0);
  for (const auto& points : per_leaf) {
    t.positions.insert(t.positions.end(), points.begin(), points.end());
    t.offsets.push_back(t.positions.size());
  }
  SortWithinLeaves(o);
  SortWithinLeaves(t);
  const auto om = MeasureLeaves(o, octree, ClassifyOptions{}, 1);
  const auto tm = MeasureLeaves(t, octree, ClassifyOptions{}, 1);

  std::array<double, 3> sum_sq{}, n{}, acc{};
  std::array<uint64_t, 3> classes{}, lost{};
  for (size_t i = 0; i < leaves.size(); ++i) {
    const int c = static_cast<int>(om[i].leaf_class);
    ++classes[c];
    if (tm[i].points == 0 || tm[i].leaf_class != om[i].leaf_class) {
      ++lost[c];
      continue;
    }
    double raw = 0, x = 0;
    if (c == 0) {
      raw = x = std::abs(tm[i].l0 - om[i].l0);
    } else {
      const double a = c == 1 ? om[i].crease_angle : om[i].solid_angle;
      const double b = c == 1 ? tm[i].crease_angle : tm[i].solid_angle;
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      raw = std::abs(b - a);
      x = raw / a;
    }
    sum_sq[c] += x * x;
    n[c] += 1;
    acc[c] += raw;
  }
  const AccuracyAggregate* got[3] = {&r->flat, &r->crease, &r->corner};
  double total_thesis = 0, total_rms = 0;
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(r->original_leaves_by_class[c], classes[c]);
    EXPECT_EQ(r->loss[c].lost(c), lost[c]);
    EXPECT_EQ(got[c]->measured, n[c]);
    if (n[c] == 0) continue;
    EXPECT_NEAR(got[c]->thesis, std::sqrt(sum_sq[c]) / n[c], 1e-12);
    EXPECT_NEAR(got[c]->rms, std::sqrt(sum_sq[c] / n[c]), 1e-12);
    EXPECT_NEAR(got[c]->accumulated, acc[c], 1e-9);
    const double share = static_cast<double>(classes[c]) / leaves.size();
    total_thesis += share * std::sqrt(sum_sq[c]) / n[c];
    total_rms += share * std::sqrt(sum_sq[c] / n[c]);
  }
  EXPECT_NEAR(r->total_thesis, total_thesis, 1e-12);
  EXPECT_NEAR(r->total_rms, total_rms, 1e-12);
  Print("fandisk 30k vs 36k", *r);
}

// Leaves get the class simplification gives them (ClassifyLeaves' acts_as: their own class, or
// their neighbourhood's for special leaves); only the plane fit's random draws differ, as the
// points are in another order.
TEST(RefinedCompareTest, ClassesAgreeWithSimplification) {
  const auto& original = Fandisk(200'000, 7);
  PointBatch cloud;
  for (const Vec3f& p : original) cloud.Append(p);
  const Octree octree = Octree::Build(cloud, OctreeOptions{});
  const LeafClasses classes = ClassifyLeaves(cloud, octree, SimplifyOptions{});
  LeafPointSets sets;
  sets.positions.assign(cloud.positions().begin(), cloud.positions().end());
  for (const Leaf& l : octree.leaves()) sets.offsets.push_back(l.begin);
  sets.offsets.push_back(cloud.size());
  SortWithinLeaves(sets);
  const auto measures = MeasureLeaves(sets, octree, ClassifyOptions{}, 1);
  uint64_t own = 0, own_agree = 0, special = 0, special_agree = 0;
  for (size_t i = 0; i < measures.size(); ++i) {
    const bool agree = classes.acts_as[i] == measures[i].leaf_class;
    if (classes.own[i] == LeafClass::kSpecial) {
      ++special;
      special_agree += agree;
      EXPECT_TRUE(measures[i].by_neighbourhood);
    } else {
      ++own;
      own_agree += agree;
      EXPECT_FALSE(measures[i].by_neighbourhood);
    }
  }
  std::printf("classes agree with simplification on %lu of %lu leaves, %lu of %lu special\n",
              own_agree, own, special_agree, special);
  EXPECT_GE(own_agree, own * 98 / 100);
  EXPECT_GE(special_agree, special * 98 / 100);
}

TEST(RefinedCompareTest, EmptyCloudsAreRefused) {
  const std::vector<Vec3f> one = {Vec3f::Zero()};
  auto r = CompareRefined({}, one, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  r = CompareRefined(one, {}, {});
  ASSERT_FALSE(r.ok());
  RefinedCompareOptions bad;
  bad.octree.leaf_capacity = 0;
  r = CompareRefined(one, one, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("leaf capacity"), std::string::npos);
}

}  // namespace
}  // namespace pcm
