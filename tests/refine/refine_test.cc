// Refinement on analytic shapes, its options and its refusals.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/base/point_limits.h"
#include "core/refine/refine.h"
#include "core/refine/refine_round.h"

namespace pcm {
namespace {

// `n` points uniformly on the unit sphere, with outward normals, tagged flat.
PointBatch Sphere(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointBatch cloud(Attributes{.normals = true, .features = true});
  while (cloud.size() < n) {
    const Vec3f v(g(rng), g(rng), g(rng));
    if (v.norm() < 1e-3f) continue;
    cloud.Append(v.normalized(), v.normalized(), Feature::kFlat);
  }
  return cloud;
}

TEST(RefineTest, ASphereRefinedTenfoldStaysOnTheSphere) {
  RefineOptions options;
  options.factor = 10;
  auto refined = Refine(Sphere(20000, 3), options);
  ASSERT_TRUE(refined.ok()) << refined.status().ToString();
  const RefineStats& stats = refined->stats;
  EXPECT_EQ(stats.output_points, 200000u);
  EXPECT_TRUE(stats.target_reached);
  double worst = 0, sum = 0;
  for (const Vec3f& p : refined->points.positions()) {
    const double off = std::abs(double(p.norm()) - 1);
    worst = std::max(worst, off);
    sum += off;
  }
  for (size_t i = 0; i < refined->points.size(); ++i) {
    ASSERT_NEAR(refined->points.normals()[i].norm(), 1.0f, 1e-4f);
    ASSERT_GT(refined->points.normals()[i].dot(refined->points.positions()[i]), 0.9f);
  }
  std::printf("sphere 20k -> 200k in %zu rounds: |r - 1| mean %.2e max %.2e, extent change %.2e\n",
              stats.rounds.size(), sum / refined->points.size(), worst, stats.extent_change);
  EXPECT_LT(worst, 0.002) << "a new point left the sphere by more than 0.2 % of its radius";
  EXPECT_LT(std::abs(stats.extent_change), 0.002) << "the model shrank or grew";
}

TEST(RefineTest, TargetsAreMetAndTheResultDoesNotDependOnThreads) {
  auto run = [](int threads, RefineOptions options) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return Refine(Sphere(5000, 9), options);
  };
  RefineOptions by_target;
  by_target.target_points = 23456;
  auto one = run(1, by_target), two = run(2, by_target);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->points.size(), 23456u);
  ASSERT_EQ(two->points.size(), one->points.size());
  for (size_t i = 0; i < one->points.size(); ++i) {
    ASSERT_EQ(one->points.positions()[i], two->points.positions()[i]) << "point " << i;
    ASSERT_EQ(one->points.normals()[i], two->points.normals()[i]);
  }
  RefineOptions by_rate;
  by_rate.rate = 1.0;
  by_rate.original_points = 50000;
  auto rated = run(2, by_rate);
  ASSERT_TRUE(rated.ok());
  EXPECT_EQ(rated->points.size(), 50000u);
  RefineOptions same;
  same.factor = 1;
  auto copy = run(2, same);
  ASSERT_TRUE(copy.ok());
  EXPECT_EQ(copy->points.size(), 5000u);
  EXPECT_TRUE(copy->stats.rounds.empty());
}

// A round's fan and point phases take seconds at millions of points; a cancel is seen inside
// them (between chunks of leaves), not only between phases.
TEST(RefineTest, ARoundsPhasesStopWhenTheJobIsCancelled) {
  PointBatch cloud = Sphere(20000, 4);
  ASSERT_TRUE(refine_internal::PrepareCloud(cloud).ok());
  const Octree tree =
      Octree::Build(cloud, refine_internal::RoundCube(BoundingBox(cloud.positions()), 0),
                    OctreeOptions{.leaf_capacity = 12});
  const refine_internal::RoundView view{cloud.positions(),
                                        cloud.normals(),
                                        cloud.features(),
                                        tree,
                                        0,
                                        static_cast<uint32_t>(tree.leaves().size())};
  std::atomic<bool> cancelled{false};
  JobContext context;
  context.cancelled = &cancelled;
  auto fans = refine_internal::BuildRoundFans(view, FanOptions{}, context);
  ASSERT_TRUE(fans.ok()) << fans.status().ToString();
  ASSERT_GT(fans->spokes(), cloud.size());
  PointBatch made(Attributes{.normals = true, .features = true});
  made.Resize(fans->spokes());
  const Vec3f untouched(7, 7, 7);
  std::fill(made.positions().begin(), made.positions().end(), untouched);

  cancelled = true;
  const auto stopped = refine_internal::BuildRoundFans(view, FanOptions{}, context);
  EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled);
  EXPECT_NE(stopped.status().message().find("building fans"), std::string::npos);
  const auto none = refine_internal::MakeRoundPoints(view, *fans, {}, made.positions(),
                                                     made.normals(), made.features(), context);
  EXPECT_EQ(none.status().code(), StatusCode::kCancelled);
  EXPECT_NE(none.status().message().find("adding points"), std::string::npos);
  // Nothing was made: every chunk was skipped.
  for (const Vec3f& p : made.positions()) ASSERT_EQ(p, untouched);
}

TEST(RefineTest, BadInputIsRefusedWithTheReason) {
  RefineOptions options;
  options.factor = 4;
  auto empty = Refine(PointBatch(Attributes{.normals = true}), options);
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);

  PointBatch bare;
  bare.Append(Vec3f(0, 0, 0));
  auto no_normals = Refine(std::move(bare), options);
  EXPECT_EQ(no_normals.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(no_normals.status().message().find("no normals"), std::string::npos);

  RefineOptions shrink;
  shrink.target_points = 100;
  auto below = Refine(Sphere(1000, 1), shrink);
  EXPECT_EQ(below.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(below.status().message().find("below the input"), std::string::npos);

  RefineOptions rate_alone;
  rate_alone.rate = 1;
  auto unknown = Refine(Sphere(1000, 1), rate_alone);
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("original point count"), std::string::npos);

  RefineOptions two;
  two.factor = 2;
  two.target_points = 5000;
  EXPECT_EQ(ValidateRefineOptions(two).code(), StatusCode::kInvalidArgument);
  RefineOptions none;
  EXPECT_EQ(ValidateRefineOptions(none).code(), StatusCode::kInvalidArgument);
}

// A target no cloud can hold is refused, naming the option, whether it is given as a count or
// comes out of a product that has no 64-bit value (factor 1e300 was undefined behaviour, then a
// target of 2^63); the most a cloud holds is still accepted.
TEST(RefineTest, TargetsBeyondTheMostACloudHoldsAreRefused) {
  auto refused = [](RefineOptions options, uint64_t input, const std::string& named) {
    auto target = RefineTarget(options, input);
    EXPECT_EQ(target.status().code(), StatusCode::kInvalidArgument) << named;
    EXPECT_NE(target.status().message().find(named), std::string::npos)
        << target.status().ToString();
    EXPECT_NE(target.status().message().find(std::to_string(kMaxCloudPoints)), std::string::npos)
        << target.status().ToString();
  };
  RefineOptions huge_factor;
  huge_factor.factor = 1e300;
  refused(huge_factor, 20'000, "factor 1e+300 × 20000 input points");
  huge_factor.factor = 0x1p63 / 1000;  // × 1000 = 2^63 exactly
  refused(huge_factor, 1000, "factor");
  huge_factor.factor = 1e12;
  refused(huge_factor, 10'000, "factor 1e+12");
  RefineOptions huge_rate;
  huge_rate.rate = 1;
  huge_rate.original_points = 1'000'000'000'000;
  refused(huge_rate, 10'000, "rate 1 × 1000000000000 original points");
  RefineOptions huge_count;
  huge_count.target_points = kMaxCloudPoints + 1;
  refused(huge_count, 10'000, "target points " + std::to_string(kMaxCloudPoints + 1));
  EXPECT_EQ(ValidateRefineOptions(huge_count).code(), StatusCode::kInvalidArgument);

  RefineOptions at_most;
  at_most.factor = double(kMaxCloudPoints) / 1000;
  const auto most = RefineTarget(at_most, 1000);
  ASSERT_TRUE(most.ok()) << most.status().ToString();
  EXPECT_EQ(*most, kMaxCloudPoints);
  RefineOptions zero;
  zero.factor = 0;
  EXPECT_NE(ValidateRefineOptions(zero).message().find("factor 0 must be at least 1"),
            std::string::npos)
      << ValidateRefineOptions(zero).ToString();
}

// Other codecs' 8-bit normals are about 1 % off unit length: such normals are renormalised and
// refine as the unit ones do; a normal further off is refused, naming the point.
TEST(RefineTest, NormalsALittleOffUnitLengthAreRenormalisedAndTheRestRefused) {
  RefineOptions options;
  options.factor = 3;
  PointBatch scaled = Sphere(3000, 4);
  for (size_t i = 0; i < scaled.size(); ++i) scaled.normals()[i] *= i % 2 ? 1.02f : 0.97f;
  auto unit = Refine(Sphere(3000, 4), options);
  auto renormalised = Refine(std::move(scaled), options);
  ASSERT_TRUE(unit.ok() && renormalised.ok()) << renormalised.status().ToString();
  ASSERT_EQ(renormalised->points.size(), unit->points.size());
  for (size_t i = 0; i < unit->points.size(); ++i) {
    ASSERT_LT((renormalised->points.positions()[i] - unit->points.positions()[i]).norm(), 1e-5f)
        << i;
  }

  PointBatch far_off = Sphere(3000, 4);
  far_off.normals()[1234] *= 1.2f;
  const Vec3f where = far_off.positions()[1234];
  auto refused = Refine(std::move(far_off), options);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find(std::to_string(where.x())), std::string::npos)
      << refused.status().ToString();
  EXPECT_NE(refused.status().message().find("length 1.2"), std::string::npos);
}

TEST(RefineTest, ACloudWithoutNeighboursSaysItFellShort) {
  PointBatch lonely(Attributes{.normals = true, .features = true});
  // Two points facing each other: neither has a neighbour on its own side to make a fan with.
  lonely.Append(Vec3f(0, 0, 0), Vec3f::UnitX(), Feature::kFlat);
  lonely.Append(Vec3f(1, 0, 0), -Vec3f::UnitX(), Feature::kFlat);
  RefineOptions options;
  options.factor = 3;
  auto refined = Refine(std::move(lonely), options);
  ASSERT_TRUE(refined.ok());
  EXPECT_FALSE(refined->stats.target_reached);
  EXPECT_FALSE(refined->stats.shortfall.empty());
  EXPECT_EQ(refined->stats.output_points, refined->points.size());
}

}  // namespace
}  // namespace pcm
