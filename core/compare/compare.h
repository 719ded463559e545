// `pcm compare`: a test cloud (compact or refined) against its original (docs/algorithms.md §5,
// thesis ch. 6), with the thesis's normalised reports and today's standard metrics.
//
//   auto report = Compare(original, test, mesh_or_null, CompareOptions{});
//
// Units: every distance is given raw (the clouds' units) and normalised by the diagonal of the
// ORIGINAL's bounding box, which is also the PSNR peak. The standard metrics and mesh distances
// compare the clouds as they are; only the refined-mode feature comparison scales the test cloud
// onto the original's box first (thesis §6.2.3).
#pragma once

#include <optional>
#include <string_view>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/compare/cloud_distances.h"
#include "core/compare/compact_bias.h"
#include "core/compare/mesh_distance.h"
#include "core/compare/refined_compare.h"
#include "core/geometry/point_batch.h"
#include "core/io/mesh_file.h"

namespace pcm {

enum class CompareMode {
  kAuto = 0,     // compact when the test has fewer than compact_below × the original's points
  kCompact = 1,  // thesis §6.1: capacity of representation and δ
  kRefined = 2,  // thesis §6.2: feature loss and accuracy over the original's octree
};
const char* CompareModeName(CompareMode mode);  // "auto", "compact", "refined"
// The mode CompareModeName names; nullopt for any other text.
std::optional<CompareMode> CompareModeNamed(std::string_view name);

struct CompareOptions {
  CompareMode mode = CompareMode::kAuto;
  // Auto mode's threshold: compact when test points < compact_below × original points. In (0, 1].
  double compact_below = 0.9;
  // D2 normals where the original has none (or a zero one): e0 of the PCA of this many nearest
  // original points, the point included. In [3, 256].
  int normal_neighbours = 16;
  // "Nothing in common": INVALID_ARGUMENT when the gap between the two bounding boxes (the
  // Euclidean distance between them, 0 when they touch or overlap) exceeds this many original
  // diagonals. Clouds that far apart share no surface, and every figure would only measure the
  // gap. >= 0.
  double max_box_gap = 1.0;
  RefinedCompareOptions refined{};  // the octree and classification of refined mode
};

// Status of the options: INVALID_ARGUMENT naming the field, the value and what is allowed.
Status ValidateCompareOptions(const CompareOptions& options);

struct CompareReport {
  CompareMode mode = CompareMode::kCompact;  // the mode that ran, never kAuto
  CloudMetrics metrics;                      // always
  std::optional<MeshDistances> mesh;         // test points to the mesh, when one was given
  std::optional<CompactReport> compact;      // compact mode
  std::optional<RefinedReport> refined;      // refined mode
  double seconds_metrics = 0;  // k-d trees, nearest neighbours, normals, Chamfer/Hausdorff/PSNR
  double seconds_mesh = 0;
  double seconds_mode = 0;  // the compact or refined report
  double seconds_total = 0;
};

// Puts `test` (offsets from `test_origin`) and `mesh` (absolute coordinates; may be null) into
// the original's frame (offsets from `original_origin`; CloudInfo::origin), so that Compare
// measures the same absolute points whatever origins the clouds were read with.
void IntoOriginalFrame(const Vec3d& original_origin, PointBatch& test, const Vec3d& test_origin,
                       TriangleMesh* mesh);

// Compares `test` against `original`. `mesh` (may be null) is the surface the original was taken
// from; the test cloud's distances to it are reported too. Uses positions, the original's normals
// (for D2, when it has them) and the test cloud's feature tags (compact mode, when it has them).
// Parallel with TBB; the report does not depend on the number of threads.
// Errors, all INVALID_ARGUMENT unless said: a cloud is empty, holds a non-finite coordinate (the
// index is named); the original's bounding box has zero diagonal (nothing to normalise by); the
// clouds have nothing in common (max_box_gap); compact mode forced on a test cloud that is not
// sparser than the original; a bad mesh (no faces, index out of range); bad options. A cloud of
// 2^32 points or more: RESOURCE_EXHAUSTED. CANCELLED when the context asks.
Result<CompareReport> Compare(const PointBatch& original, const PointBatch& test,
                              const TriangleMesh* mesh, const CompareOptions& options = {},
                              const JobContext& context = {});

}  // namespace pcm
