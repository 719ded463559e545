// Refined vs original (docs/algorithms.md §5, thesis §6.2): feature loss and feature accuracy over
// the original's octree leaves (Tables 13–14 layout).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "core/base/status.h"
#include "core/features/classify.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

struct RefinedCompareOptions {
  OctreeOptions octree{};      // built on the original: leaf_capacity 20 (thesis §4.4.1)
  ClassifyOptions classify{};  // Table 6 thresholds and the plane fit, as simplification uses
  uint64_t seed = 1;           // with each leaf's key, seeds the plane fits of both clouds alike
  // Thesis §6.2.3: scale the test cloud per axis onto the original's bounding box before the
  // comparison (the approximating scheme shrinks it). Off: compare the clouds as they are.
  bool scale_to_reference = true;
};

// INVALID_ARGUMENT naming the option, the value and what is allowed.
Status ValidateRefinedCompareOptions(const RefinedCompareOptions& options);

// Leaves of one class in the original, by what they are in the test cloud.
struct FeatureLossRow {
  uint64_t leaves = 0;                           // original leaves of this class
  std::array<uint64_t, kFeatureCount> became{};  // test class, flat/crease/corner; [class] = kept
  uint64_t vanished = 0;                         // no test point falls in the leaf
  uint64_t kept(int own_class) const { return became[own_class]; }
  uint64_t lost(int own_class) const { return leaves - kept(own_class); }
};

// One accuracy figure over the leaves that kept their class and could be measured in both clouds.
// x is the normalised bias of a leaf: D_F = |Δλ0| for flat leaves, D_C / A_C for creases and
// D_R / A_R for corners (A = the original's angle).
struct AccuracyAggregate {
  uint64_t measured = 0;    // leaves with x
  uint64_t unmeasured = 0;  // leaves that kept their class but lack the measure in either cloud
  // Σ D before normalisation: Σ|Δλ0|, Σ|ΔB| in radians, Σ|ΔΩ| in steradians (the "Errors of
  // flatness / creases / corners" accumulations of Tables 13–14).
  double accumulated = 0;
  double thesis = 0;  // (1/n) sqrt(Σ x²), §6.2.2's "least square root" (not an RMS)
  double rms = 0;     // sqrt(Σ x² / n), the true RMS
  double mean = 0;
  double max = 0;
};

struct RefinedReport {
  uint64_t original_points = 0;
  uint64_t test_points = 0;
  // Per-axis factors applied to the test cloud (original extent / test extent; 1 where the test
  // extent is 0 or scaling is off), and the measured shrink (test extent / original extent − 1).
  Vec3d scale = Vec3d::Ones();
  Vec3d shrink = Vec3d::Zero();
  uint64_t leaves = 0;
  std::array<uint64_t, kFeatureCount> original_leaves_by_class{};  // flat, crease, corner
  std::array<uint64_t, kFeatureCount> test_leaves_by_class{};      // of leaves not vanished
  uint64_t special_original = 0;  // original leaves classified by their neighbourhood
  uint64_t special_test = 0;
  // Test points in cells where the original has no leaf: they take no part in the comparison.
  uint64_t test_points_outside = 0;
  // Feature loss leaf by leaf, by original class: leaves whose class changed or that vanished.
  // Strict: on leaves of a few points sampling noise alone changes some classes (two independent
  // 1 M samples of fandisk: about 17 % of crease leaves, nearly all classified by neighbourhood).
  std::array<FeatureLossRow, kFeatureCount> loss{};
  // Feature loss as thesis §6.2.1 counts it ("Missed Features" of Tables 13–14): the difference
  // of the numbers of leaves of each class, original − test (negative when the test has more).
  std::array<int64_t, kFeatureCount> missed{};
  AccuracyAggregate flat, crease, corner;
  // P_F, P_C, P_R: each class's share of the original's leaves (fractions summing to 1).
  std::array<double, kFeatureCount> share{};
  // P_F·D̄F + P_C·D̄C + P_R·D̄R, with D̄ the thesis's aggregate ("Normalized Report" of Tables
  // 13–14, a fraction) and with D̄ the true RMS.
  double total_thesis = 0;
  double total_rms = 0;
};

// Builds the octree on the original, scales the test cloud per axis onto the original's box,
// distributes the test points over the original's leaves (the same root cube and the same
// leaves: a test point belongs to the leaf whose cell contains it), classifies both clouds leaf by
// leaf (leaf_measures.h) and compares them. Parallel and deterministic.
// INVALID_ARGUMENT for an empty cloud or bad options.
Result<RefinedReport> CompareRefined(std::span<const Vec3f> original, std::span<const Vec3f> test,
                                     const RefinedCompareOptions& options);

}  // namespace pcm
