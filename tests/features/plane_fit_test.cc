#include "core/features/plane_fit.h"

#include <gtest/gtest.h>

#include "tests/features/synthetic.h"

namespace pcm {
namespace {

TEST(PlaneFitTest, FindsTheTwoFacesOfACrease) {
  Rng points_rng(3);
  const auto points = testing::CreasePoints(40, 1.0f, points_rng);
  Rng rng(99);
  const PlaneFit fit = FitPlanes(points, PlaneFitOptions{.tolerance = 0.02}, rng);
  ASSERT_GE(fit.plane_count, 2);
  EXPECT_NEAR(fit.Share(0) + fit.Share(1), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(fit.planes[0].normal.dot(fit.planes[1].normal)), 0.0, 1e-5);
  for (int k = 0; k < 2; ++k) {
    const Vec3d n = fit.planes[k].normal.cwiseAbs();
    EXPECT_NEAR(std::max(n.x(), n.y()), 1.0, 1e-5);
  }
}

TEST(PlaneFitTest, FindsThreeFacesOfACornerAndIsSeeded) {
  Rng points_rng(4);
  const auto points = testing::CornerPoints(30, 1.0f, points_rng);
  Rng a(1), b(1);
  const PlaneFit fit = FitPlanes(points, PlaneFitOptions{.tolerance = 0.02}, a);
  const PlaneFit again = FitPlanes(points, PlaneFitOptions{.tolerance = 0.02}, b);
  ASSERT_EQ(fit.plane_count, 3);
  EXPECT_EQ(fit.inliers, again.inliers);
  EXPECT_EQ(fit.inliers[0] + fit.inliers[1] + fit.inliers[2], 30u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(fit.planes[k].normal, again.planes[k].normal);
}

}  // namespace
}  // namespace pcm
