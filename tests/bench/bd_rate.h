// Rate-distortion curves and the Bjøntegaard delta rate (BD-rate) between two of them, as the
// codec benchmark reports them. Pure functions: no files, no clocks.
#pragma once

#include <optional>
#include <vector>

namespace pcm::bench {

// One point of a rate-distortion curve.
struct RdPoint {
  double bits_per_point = 0;  // the rate; > 0
  double psnr_db = 0;         // the distortion, as PSNR in dB; finite
};

// The Bjøntegaard delta rate of `test` against `anchor`, in percent: negative when `test` needs
// fewer bits for the same PSNR (-50 means half the bits). Each curve's ln(rate) is fitted as a
// polynomial of PSNR (cubic, least squares when a curve has more than 4 points; of degree n - 1
// for n < 4 points), both fits are integrated over the PSNR interval both curves cover, and the
// mean difference d gives exp(d) - 1. The points may come in any order.
// Nullopt when a curve has fewer than 2 points with distinct PSNRs, a rate is not positive or a
// value is not finite, or the curves' PSNR ranges do not overlap (or touch at one value only).
std::optional<double> BdRatePercent(const std::vector<RdPoint>& test,
                                    const std::vector<RdPoint>& anchor);

// The same with each curve's ln(rate) interpolated linearly between its points (sorted by PSNR)
// instead of fitted: no polynomial to swing between points far apart in PSNR, where a cubic fit
// of a curve that is nearly flat in PSNR can be off by orders of magnitude. Nullopt as above.
std::optional<double> PiecewiseBdRatePercent(const std::vector<RdPoint>& test,
                                             const std::vector<RdPoint>& anchor);

// The rate `curve` needs for `psnr_db`: ln(rate) interpolated linearly in PSNR between the two
// points of the curve that bracket it (after sorting by PSNR). Nullopt when `psnr_db` lies
// outside the curve's PSNR range (no extrapolation) or the curve is empty. A PSNR two points
// share takes the lower rate.
std::optional<double> RateAtPsnr(const std::vector<RdPoint>& curve, double psnr_db);

}  // namespace pcm::bench
