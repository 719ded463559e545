#include "tests/bench/bd_rate.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

namespace pcm::bench {

namespace {

// ln(rate) as a polynomial of x = (psnr - center) / scale; scaling keeps the normal equations of
// PSNRs near 60 to 90 dB well conditioned.
struct LogRateFit {
  double center = 0;
  double scale = 1;
  Eigen::VectorXd coefficients;  // of x^0, x^1, ...

  // The integral of the fit over psnr in [low, high].
  double Integral(double low, double high) const {
    const double a = (low - center) / scale, b = (high - center) / scale;
    double sum = 0;
    for (int k = 0; k < coefficients.size(); ++k) {
      sum += coefficients[k] * (std::pow(b, k + 1) - std::pow(a, k + 1)) / (k + 1);
    }
    return sum * scale;
  }
};

bool IsUsable(const std::vector<RdPoint>& curve) {
  std::set<double> psnrs;
  for (const RdPoint& p : curve) {
    if (!std::isfinite(p.psnr_db) || !std::isfinite(p.bits_per_point) || p.bits_per_point <= 0) {
      return false;
    }
    psnrs.insert(p.psnr_db);
  }
  return psnrs.size() >= 2;
}

// REQUIRES: IsUsable(curve).
LogRateFit FitLogRate(const std::vector<RdPoint>& curve) {
  std::set<double> psnrs;
  for (const RdPoint& p : curve) psnrs.insert(p.psnr_db);
  const int degree = std::min<int>(3, psnrs.size() - 1);
  LogRateFit fit;
  fit.center = (*psnrs.begin() + *psnrs.rbegin()) / 2;
  fit.scale = (*psnrs.rbegin() - *psnrs.begin()) / 2;
  Eigen::MatrixXd powers(curve.size(), degree + 1);
  Eigen::VectorXd log_rates(curve.size());
  for (size_t i = 0; i < curve.size(); ++i) {
    const double x = (curve[i].psnr_db - fit.center) / fit.scale;
    for (int k = 0; k <= degree; ++k) powers(i, k) = std::pow(x, k);
    log_rates[i] = std::log(curve[i].bits_per_point);
  }
  fit.coefficients = powers.colPivHouseholderQr().solve(log_rates);
  return fit;
}

double MinPsnr(const std::vector<RdPoint>& curve) {
  return std::min_element(curve.begin(), curve.end(),
                          [](const RdPoint& a, const RdPoint& b) { return a.psnr_db < b.psnr_db; })
      ->psnr_db;
}

double MaxPsnr(const std::vector<RdPoint>& curve) {
  return std::max_element(curve.begin(), curve.end(),
                          [](const RdPoint& a, const RdPoint& b) { return a.psnr_db < b.psnr_db; })
      ->psnr_db;
}

// The integral of ln(RateAtPsnr(curve, psnr)) over [low, high], exact for the piecewise-linear
// function: trapezoids between the curve's own PSNRs. REQUIRES: [low, high] within the curve.
double PiecewiseIntegral(const std::vector<RdPoint>& curve, double low, double high) {
  std::set<double> breaks = {low, high};
  for (const RdPoint& p : curve) {
    if (p.psnr_db > low && p.psnr_db < high) breaks.insert(p.psnr_db);
  }
  double sum = 0, previous = low;
  double previous_log = std::log(*RateAtPsnr(curve, low));
  for (double psnr : breaks) {
    if (psnr == low) continue;
    const double log_rate = std::log(*RateAtPsnr(curve, psnr));
    sum += (psnr - previous) * (previous_log + log_rate) / 2;
    previous = psnr;
    previous_log = log_rate;
  }
  return sum;
}

// The common PSNR interval of two usable curves, or nullopt when it is empty or one value.
std::optional<std::pair<double, double>> Overlap(const std::vector<RdPoint>& test,
                                                 const std::vector<RdPoint>& anchor) {
  if (!IsUsable(test) || !IsUsable(anchor)) return std::nullopt;
  const double low = std::max(MinPsnr(test), MinPsnr(anchor));
  const double high = std::min(MaxPsnr(test), MaxPsnr(anchor));
  if (!(high > low)) return std::nullopt;
  return std::make_pair(low, high);
}

}  // namespace

std::optional<double> BdRatePercent(const std::vector<RdPoint>& test,
                                    const std::vector<RdPoint>& anchor) {
  const auto overlap = Overlap(test, anchor);
  if (!overlap) return std::nullopt;
  const auto [low, high] = *overlap;
  const double mean_difference =
      (FitLogRate(test).Integral(low, high) - FitLogRate(anchor).Integral(low, high)) /
      (high - low);
  return 100 * (std::exp(mean_difference) - 1);
}

std::optional<double> PiecewiseBdRatePercent(const std::vector<RdPoint>& test,
                                             const std::vector<RdPoint>& anchor) {
  const auto overlap = Overlap(test, anchor);
  if (!overlap) return std::nullopt;
  const auto [low, high] = *overlap;
  const double mean_difference =
      (PiecewiseIntegral(test, low, high) - PiecewiseIntegral(anchor, low, high)) / (high - low);
  return 100 * (std::exp(mean_difference) - 1);
}

std::optional<double> RateAtPsnr(const std::vector<RdPoint>& curve, double psnr_db) {
  std::vector<RdPoint> sorted = curve;
  std::sort(sorted.begin(), sorted.end(), [](const RdPoint& a, const RdPoint& b) {
    return a.psnr_db != b.psnr_db ? a.psnr_db < b.psnr_db : a.bits_per_point < b.bits_per_point;
  });
  if (sorted.empty() || psnr_db < sorted.front().psnr_db || psnr_db > sorted.back().psnr_db) {
    return std::nullopt;
  }
  for (const RdPoint& p : sorted) {
    if (p.psnr_db == psnr_db) return p.bits_per_point;  // the lowest rate of that PSNR
  }
  const auto above =
      std::upper_bound(sorted.begin(), sorted.end(), psnr_db,
                       [](double value, const RdPoint& p) { return value < p.psnr_db; });
  const RdPoint& a = *(above - 1);
  const RdPoint& b = *above;
  const double t = (psnr_db - a.psnr_db) / (b.psnr_db - a.psnr_db);
  return std::exp(std::log(a.bits_per_point) +
                  t * (std::log(b.bits_per_point) - std::log(a.bits_per_point)));
}

}  // namespace pcm::bench
