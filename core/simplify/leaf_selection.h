// Which points represent a leaf in the compact cloud (docs/algorithms.md §3, thesis §4.4.3–4.4.5).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "core/features/classify.h"
#include "core/geometry/point_batch.h"

namespace pcm {

// A leaf's local geometry, derived from its features, with all normals in one local orientation
// (the leaf's sign from LeafOrienter flips them together).
struct LeafGeometry {
  LeafClass leaf_class =
      LeafClass::kFlat;           // kSpecial is never used here: a lone special leaf is flat
  Vec3d normal = Vec3d::UnitZ();  // the leaf's normal, used for orientation
  Vec3d mean = Vec3d::Zero();
  int plane_count = 0;  // 2 for a fitted crease, 3 for a fitted corner, else 0
  std::array<Vec3d, 3> plane_normals;
  std::array<Vec3d, 3> plane_points;
  Vec3d anchor = Vec3d::Zero();  // crease: the crease line's point nearest the mean; corner: apex
  Vec3d direction = Vec3d::Zero();  // crease: unit direction of the crease line
};

// Frames a classified leaf. Crease and corner plane normals are signed to point from the mean
// towards the crease line or apex (outward on convex features); the leaf normal is their sum.
LeafGeometry MakeLeafGeometry(const LeafFeatures& features);

// Whether the crease line or corner apex found around a special leaf runs through the leaf itself
// (within half a cell of one of its points); a leaf beside a crease lies on one of its faces.
bool FeatureCrossesLeaf(const LeafGeometry& geometry, std::span<const Vec3f> points,
                        double cell_side);

// Appends `keep` points representing the leaf to `out` (which has normals and features), with
// normals multiplied by `sign`. `points` are the leaf's own points followed by those of special
// leaves merged into it. Flat: the point nearest the mean, then farthest-point spread. Crease: two
// thirds of `keep` (rounded up) along the fitted crease line (tag crease), then spread points of
// the two planes (tag flat, normal of their plane). Corner: the apex (tag corner, normal the
// corner direction), points on the three crease rays from it (tag crease), then spread points.
// Feature points are the fitted places themselves on a sharp feature (every point of the leaf on
// its planes), else the leaf's points nearest them, so that they lie on a rounded surface.
// Without a usable fit the thesis's fallbacks apply. REQUIRES: keep <= points.size().
void SelectLeafPoints(std::span<const Vec3f> points, const LeafGeometry& geometry, uint32_t keep,
                      int8_t sign, PointBatch& out);

// How many points leaves keep, relative to each other (thesis §4.4.3–4.4.5, turned into a budget:
// docs/algorithms.md §3).
struct KeepCounts {
  double flat_two_above_l0 = 0.03;     // §4.4.3: two points when λ0 > 0.03 ...
  double flat_three_above_l0 = 0.075;  // ... and three when λ0 > 0.075
  // What a crease or corner leaf keeps before any flat one: its crease line's two points, its apex.
  uint32_t crease_minimum = 2;
  uint32_t corner_minimum = 1;
  // Density of feature leaves relative to flat ones once minimums are met.
  float feature_weight = 2;
};
// The thesis's count for a flat leaf by its λ0: 1, 2 or 3 (§4.4.3), used as its weight.
uint32_t FlatLeafWeight(double l0, const KeepCounts& counts);

}  // namespace pcm
