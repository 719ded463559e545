// The standard cloud-to-cloud metrics of docs/algorithms.md §5: symmetric Chamfer and Hausdorff
// distances, and MPEG-style D1 (point-to-point) and D2 (point-to-plane) PSNR.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/kd_tree.h"
#include "core/geometry/point_batch.h"

namespace pcm {

// For every query point, its nearest point in a target cloud.
struct NearestMatch {
  std::vector<uint32_t> index;      // into the target cloud
  std::vector<double> distance_sq;  // squared Euclidean distance, in double from the positions
};

// Nearest target (the cloud `targets` indexes) of every query, in parallel. Deterministic.
// REQUIRES: targets.size() > 0 and `target_points` is the span `targets` was built over.
NearestMatch MatchNearest(const PointKdTree& targets, std::span<const Vec3f> target_points,
                          std::span<const Vec3f> queries);

// Unit normals of a reference cloud for D2: the given normal where it is finite and not zero
// (renormalised), otherwise e0 of the PCA (core/features/pca.h) of the `neighbours` nearest
// reference points, the point itself included. `estimated` receives how many were estimated.
// REQUIRES: `tree` indexes `points`; normals empty or points.size() long; neighbours >= 3.
std::vector<Vec3f> ReferenceNormals(const PointKdTree& tree, std::span<const Vec3f> points,
                                    std::span<const Vec3f> normals, int neighbours,
                                    uint64_t& estimated);

// Nearest-neighbour distances one way: from each point of one cloud to the other cloud.
struct DirectedDistances {
  double mean = 0;  // mean distance: this direction's Chamfer term
  double rms = 0;   // sqrt of the mean squared distance: sqrt of this direction's D1 MSE
  double max = 0;   // the one-sided Hausdorff distance
};

// Mean, RMS and max of the square roots of `distance_sq`, summed in index order (so the result
// does not depend on how the values were computed in parallel). Zero for an empty span.
DirectedDistances SummariseSquared(std::span<const double> distance_sq);

// Distances between the clouds in one unit (raw, or divided by the reference diagonal).
struct DistanceSummary {
  DirectedDistances test_to_reference;
  DirectedDistances reference_to_test;
  double chamfer = 0;    // (test_to_reference.mean + reference_to_test.mean) / 2
  double hausdorff = 0;  // max(test_to_reference.max, reference_to_test.max)
  // Point-to-plane RMS each way: sqrt of the D2 MSE of that direction.
  double plane_rms_test_to_reference = 0;
  double plane_rms_reference_to_test = 0;
};

// One PSNR metric as MPEG's pc_error computes it: a mean squared error each way, the symmetric
// MSE the larger of the two, PSNR = 10 log10(peak² / MSE) dB with peak = the reference's
// bounding-box diagonal. Identical clouds have MSE 0 and PSNR +infinity (the JSON report writes
// null for it).
struct PsnrMetric {
  double mse_test_to_reference = 0;  // raw units²
  double mse_reference_to_test = 0;
  double mse = 0;
  double psnr_db = 0;
};

struct CloudMetrics {
  uint64_t reference_points = 0;
  uint64_t test_points = 0;
  double diagonal = 0;  // reference bounding-box diagonal: the unit of `normalised`, the peak
  DistanceSummary raw;
  DistanceSummary normalised;  // raw / diagonal
  // D1: squared distance to the nearest point of the other cloud.
  PsnrMetric d1;
  // D2: the error vector to the nearest point projected on a reference normal. Test → reference:
  // the normal of the reference point found; reference → test: the normal of the reference
  // point itself (its tangent plane's distance to the nearest test point). pc_error transfers
  // reference normals to the test cloud for that direction instead; with the reference's own
  // normal, D2 needs no normals on the test cloud at all.
  PsnrMetric d2;
  uint64_t normals_estimated = 0;  // reference points whose D2 normal came from PCA
};

// PSNR in dB of `mse` for `peak`: +infinity for mse == 0. REQUIRES: peak > 0, mse >= 0.
double PsnrDb(double mse, double peak);

// The metrics from the two nearest-point matches. `normals` are ReferenceNormals().
// REQUIRES: diagonal > 0; test_to_reference matches `test` into `reference` and
// reference_to_test the other way.
CloudMetrics ComputeCloudMetrics(std::span<const Vec3f> reference, std::span<const Vec3f> test,
                                 std::span<const Vec3f> normals,
                                 const NearestMatch& test_to_reference,
                                 const NearestMatch& reference_to_test, double diagonal);

}  // namespace pcm
