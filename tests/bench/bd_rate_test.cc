#include "tests/bench/bd_rate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace pcm::bench {
namespace {

// The curve of rate(psnr) at the given PSNRs.
std::vector<RdPoint> Curve(const std::vector<double>& psnrs,
                           const std::function<double(double)>& rate) {
  std::vector<RdPoint> curve;
  for (double psnr : psnrs) curve.push_back({.bits_per_point = rate(psnr), .psnr_db = psnr});
  return curve;
}

// ln(rate) a cubic of PSNR, so that the fits are exact.
double CubicRate(double psnr) {
  const double x = psnr - 70;
  return std::exp(0.5 + 0.12 * x - 0.002 * x * x + 0.0001 * x * x * x);
}

TEST(BdRateTest, HalfTheRateAtEveryPsnrIsMinusFiftyPercent) {
  const auto anchor = Curve({60, 64, 68, 72, 76, 80, 84, 88}, CubicRate);
  // Sampled at other PSNRs, and only 5 of them: the fits still describe the same curves.
  const auto test = Curve({62, 67, 71, 79, 86}, [](double p) { return CubicRate(p) / 2; });
  const auto bd = BdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, -50.0, 1e-9);
  const auto reverse = BdRatePercent(anchor, test);
  ASSERT_TRUE(reverse.has_value());
  EXPECT_NEAR(*reverse, 100.0, 1e-9);
}

TEST(BdRateTest, IntegratesOverThePartialOverlapOnly) {
  // anchor: ln r = 0.1 p on [30, 40]; test: ln r = 0.2 p - 3.5 on [35, 45]. On the overlap
  // [35, 40] the difference 0.1 p - 3.5 averages 0.1 * 37.5 - 3.5 = 0.25: exp(0.25) - 1.
  const auto anchor = Curve({30, 32.5, 35, 37.5, 40}, [](double p) { return std::exp(0.1 * p); });
  const auto test =
      Curve({35, 37.5, 40, 42.5, 45}, [](double p) { return std::exp(0.2 * p - 3.5); });
  const auto bd = BdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, 100 * (std::exp(0.25) - 1), 1e-9);  // 28.40 %
}

TEST(BdRateTest, LeastSquaresOverMoreThanFourPoints) {
  // Noise of +-1 % in rate around the cubic: the fit averages it out, and the answer stays close.
  const auto anchor = Curve({60, 64, 68, 72, 76, 80, 84, 88}, CubicRate);
  auto test = Curve({60, 64, 68, 72, 76, 80, 84, 88}, [](double p) { return CubicRate(p) / 2; });
  for (size_t i = 0; i < test.size(); ++i) test[i].bits_per_point *= i % 2 ? 1.01 : 0.99;
  const auto bd = BdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, -50.0, 0.5);
}

TEST(BdRateTest, TakesThePointsInAnyOrder) {
  const auto anchor = Curve({88, 60, 76, 64, 80, 68}, CubicRate);
  const auto test = Curve({71, 62, 86, 67}, [](double p) { return CubicRate(p) * 0.3; });
  const auto bd = BdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, -70.0, 1e-9);
}

TEST(BdRateTest, FewerThanFourPointsFitALowerDegree) {
  // ln r linear in PSNR: two or three points fit it exactly.
  const auto line = [](double p) { return std::exp(0.2 * p - 10); };
  const auto anchor = Curve({60, 70, 80}, line);
  const auto test = Curve({65, 75}, [&](double p) { return line(p) * 0.25; });
  const auto bd = BdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, -75.0, 1e-9);
}

TEST(BdRateTest, NoAnswerWithoutAnOverlapOrWithBadCurves) {
  const auto anchor = Curve({60, 64, 68, 72}, CubicRate);
  EXPECT_FALSE(BdRatePercent(Curve({73, 75, 80, 85}, CubicRate), anchor).has_value());
  EXPECT_FALSE(BdRatePercent(Curve({72, 75, 80, 85}, CubicRate), anchor).has_value());  // touch
  EXPECT_FALSE(BdRatePercent(Curve({62}, CubicRate), anchor).has_value());
  EXPECT_FALSE(BdRatePercent(Curve({62, 62, 62}, CubicRate), anchor).has_value());
  EXPECT_FALSE(BdRatePercent({{0.0, 61}, {1.0, 65}}, anchor).has_value());
  EXPECT_FALSE(BdRatePercent({{1.0, 61}, {2.0, INFINITY}}, anchor).has_value());
  EXPECT_FALSE(BdRatePercent({}, anchor).has_value());
}

TEST(PiecewiseBdRateTest, HalfTheRateAtEveryPsnrIsMinusFiftyPercent) {
  // ln r linear in PSNR, so that linear interpolation is exact at any sampling.
  const auto line = [](double p) { return std::exp(0.15 * p - 9); };
  const auto anchor = Curve({60, 64, 68, 72, 76, 80, 84, 88}, line);
  const auto test = Curve({62, 67, 71, 79, 86}, [&](double p) { return line(p) / 2; });
  const auto bd = PiecewiseBdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, -50.0, 1e-9);
}

TEST(PiecewiseBdRateTest, IntegratesOverThePartialOverlapOnly) {
  // The cubic test's curves, both straight in ln r: exp(0.25) - 1 as well.
  const auto anchor = Curve({30, 32.5, 35, 37.5, 40}, [](double p) { return std::exp(0.1 * p); });
  const auto test =
      Curve({35, 37.5, 40, 42.5, 45}, [](double p) { return std::exp(0.2 * p - 3.5); });
  const auto bd = PiecewiseBdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, 100 * (std::exp(0.25) - 1), 1e-9);
}

TEST(PiecewiseBdRateTest, StaysSensibleWhereTheCubicFitSwings) {
  // A test curve nearly flat in PSNR with one point far below the others, as the refined pcm
  // curves are: a cubic through it swings between 52 and 64 dB; linear pieces do not. By hand:
  // anchor ln r = 0.16 p - 9.2 (straight); test ln r from ln 0.25 at 52 dB to ln 0.4 at 64 dB.
  const auto anchor = Curve({52, 58, 64, 70}, [](double p) { return std::exp(0.16 * p - 9.2); });
  const std::vector<RdPoint> test = {{0.25, 52}, {0.4, 64}, {0.8, 64.5}, {1.6, 64.7}, {3.0, 65}};
  // Over [52, 65]: anchor mean ln r = 0.16 * 58.5 - 9.2 = 0.16. Test: [52, 64] trapezoid
  // 12 * (ln 0.25 + ln 0.4) / 2, then three more trapezoids.
  const double test_integral =
      12 * (std::log(0.25) + std::log(0.4)) / 2 + 0.5 * (std::log(0.4) + std::log(0.8)) / 2 +
      0.2 * (std::log(0.8) + std::log(1.6)) / 2 + 0.3 * (std::log(1.6) + std::log(3.0)) / 2;
  const double expected = 100 * (std::exp(test_integral / 13 - 0.16) - 1);
  const auto bd = PiecewiseBdRatePercent(test, anchor);
  ASSERT_TRUE(bd.has_value());
  EXPECT_NEAR(*bd, expected, 1e-9);
  EXPECT_LT(*bd, -50);
  EXPECT_FALSE(PiecewiseBdRatePercent(Curve({73, 80}, CubicRate), anchor).has_value());
}

TEST(RateAtPsnrTest, InterpolatesLogRateLinearlyBetweenTheBracketingPoints) {
  const std::vector<RdPoint> curve = {{8.0, 70}, {1.0, 50}, {2.0, 60}};
  EXPECT_NEAR(*RateAtPsnr(curve, 55), std::sqrt(2.0), 1e-12);  // halfway in ln(rate)
  EXPECT_NEAR(*RateAtPsnr(curve, 67.5), std::pow(2.0, 2.5), 1e-12);
  EXPECT_DOUBLE_EQ(*RateAtPsnr(curve, 60), 2.0);
  EXPECT_DOUBLE_EQ(*RateAtPsnr(curve, 50), 1.0);
  EXPECT_DOUBLE_EQ(*RateAtPsnr(curve, 70), 8.0);
}

TEST(RateAtPsnrTest, NoExtrapolation) {
  const std::vector<RdPoint> curve = {{1.0, 50}, {2.0, 60}};
  EXPECT_FALSE(RateAtPsnr(curve, 49.9).has_value());
  EXPECT_FALSE(RateAtPsnr(curve, 60.1).has_value());
  EXPECT_FALSE(RateAtPsnr({}, 55).has_value());
}

TEST(RateAtPsnrTest, ASharedPsnrTakesTheLowerRate) {
  const std::vector<RdPoint> curve = {{3.0, 60}, {1.0, 50}, {2.0, 60}};
  EXPECT_DOUBLE_EQ(*RateAtPsnr(curve, 60), 2.0);
}

}  // namespace
}  // namespace pcm::bench
