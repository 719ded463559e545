#include "core/compare/compare.h"

#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include <tbb/parallel_invoke.h>

#include "core/geometry/box.h"
#include "core/geometry/kd_tree.h"
#include "core/io/origin.h"

namespace pcm {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string PointText(const Vec3f& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return buffer;
}

Status CheckCloud(const PointBatch& cloud, const char* name) {
  if (cloud.empty())
    return InvalidArgumentError(std::string("the ") + name + " cloud has no points");
  if (cloud.size() >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError(std::string("the ") + name + " cloud has " +
                                  std::to_string(cloud.size()) +
                                  " points; compare takes at most 2^32 - 1");
  }
  const auto positions = cloud.positions();
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) {
      return InvalidArgumentError(std::string("the ") + name + " cloud's point " +
                                  std::to_string(i) + " has a non-finite coordinate " +
                                  PointText(positions[i]));
    }
  }
  return Status::Ok();
}

// Euclidean distance between two boxes; 0 when they touch or overlap.
double BoxGap(const Box3f& a, const Box3f& b) {
  const Vec3d gap = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(Vec3f::Zero()).cast<double>();
  return gap.norm();
}

Status CheckInCommon(const Box3f& original, const Box3f& test, double max_gap) {
  const double diagonal = original.Diagonal();
  if (!(diagonal > 0)) {
    return InvalidArgumentError(
        "the original cloud's bounding box has zero diagonal (every point at " +
        PointText(original.min) + "): there is no scale to normalise distances by");
  }
  const double gap = BoxGap(original, test);
  if (gap > max_gap * diagonal) {
    return InvalidArgumentError(
        "the clouds have nothing in common: their bounding boxes are " + Number(gap) + " apart, " +
        Number(gap / diagonal) + " original diagonals (at most " + Number(max_gap) +
        " allowed); original box " + PointText(original.min) + " - " + PointText(original.max) +
        ", test box " + PointText(test.min) + " - " + PointText(test.max));
  }
  return Status::Ok();
}

CompareMode ResolveMode(const CompareOptions& options, size_t original, size_t test) {
  if (options.mode != CompareMode::kAuto) return options.mode;
  return static_cast<double>(test) < options.compact_below * static_cast<double>(original)
             ? CompareMode::kCompact
             : CompareMode::kRefined;
}

}  // namespace

const char* CompareModeName(CompareMode mode) {
  switch (mode) {
    case CompareMode::kAuto:
      return "auto";
    case CompareMode::kCompact:
      return "compact";
    case CompareMode::kRefined:
      return "refined";
  }
  return "unknown";
}

std::optional<CompareMode> CompareModeNamed(std::string_view name) {
  for (CompareMode mode : {CompareMode::kAuto, CompareMode::kCompact, CompareMode::kRefined}) {
    if (name == CompareModeName(mode)) return mode;
  }
  return std::nullopt;
}

Status ValidateCompareOptions(const CompareOptions& options) {
  if (!(options.compact_below > 0 && options.compact_below <= 1)) {
    return InvalidArgumentError("compact_below " + Number(options.compact_below) +
                                " is outside (0, 1]: it is a share of the original's points");
  }
  if (options.normal_neighbours < 3 || options.normal_neighbours > 256) {
    return InvalidArgumentError("normal_neighbours " + std::to_string(options.normal_neighbours) +
                                " is outside [3, 256]");
  }
  if (!(options.max_box_gap >= 0)) {
    return InvalidArgumentError("max_box_gap " + Number(options.max_box_gap) +
                                " must be at least 0 (original diagonals)");
  }
  return ValidateRefinedCompareOptions(options.refined).WithContext("refined");
}

Result<CompareReport> Compare(const PointBatch& original, const PointBatch& test,
                              const TriangleMesh* mesh, const CompareOptions& options,
                              const JobContext& context) {
  const auto start = Clock::now();
  PCM_RETURN_IF_ERROR(ValidateCompareOptions(options));
  PCM_RETURN_IF_ERROR(CheckCloud(original, "original"));
  PCM_RETURN_IF_ERROR(CheckCloud(test, "test"));
  const Box3f original_box = BoundingBox(original.positions());
  PCM_RETURN_IF_ERROR(
      CheckInCommon(original_box, BoundingBox(test.positions()), options.max_box_gap));
  CompareReport report;
  report.mode = ResolveMode(options, original.size(), test.size());
  if (report.mode == CompareMode::kCompact && test.size() >= original.size()) {
    return InvalidArgumentError("compact mode needs a test cloud sparser than the original: " +
                                std::to_string(test.size()) + " test points, " +
                                std::to_string(original.size()) + " original points");
  }
  std::optional<TriangleBvh> bvh;
  if (mesh != nullptr) {
    auto built = TriangleBvh::Build(*mesh);
    if (!built.ok()) return built.status().WithContext("mesh");
    bvh.emplace(std::move(built).value());
  }
  const double diagonal = original_box.Diagonal();

  auto phase = Clock::now();
  context.Report(Phase::kBuild, 0, 2);
  std::unique_ptr<PointKdTree> original_tree_ptr, test_tree_ptr;  // built side by side
  tbb::parallel_invoke(
      [&] { original_tree_ptr = std::make_unique<PointKdTree>(original.positions()); },
      [&] { test_tree_ptr = std::make_unique<PointKdTree>(test.positions()); });
  const PointKdTree& original_tree = *original_tree_ptr;
  const PointKdTree& test_tree = *test_tree_ptr;
  context.Report(Phase::kBuild, 2, 2);
  if (context.IsCancelled()) return CancelledError("compare cancelled while building k-d trees");
  context.Report(Phase::kAnalyze, 0, 3);
  const NearestMatch test_to_original =
      MatchNearest(original_tree, original.positions(), test.positions());
  const NearestMatch original_to_test =
      MatchNearest(test_tree, test.positions(), original.positions());
  context.Report(Phase::kAnalyze, 1, 3);
  if (context.IsCancelled()) return CancelledError("compare cancelled while matching points");
  uint64_t estimated = 0;
  const std::vector<Vec3f> normals =
      ReferenceNormals(original_tree, original.positions(), original.normals(),
                       options.normal_neighbours, estimated);
  report.metrics = ComputeCloudMetrics(original.positions(), test.positions(), normals,
                                       test_to_original, original_to_test, diagonal);
  report.metrics.normals_estimated = estimated;
  report.seconds_metrics = SecondsSince(phase);
  context.Report(Phase::kAnalyze, 2, 3);
  if (context.IsCancelled()) return CancelledError("compare cancelled after the distances");

  if (bvh) {
    phase = Clock::now();
    report.mesh = DistancesToMesh(*bvh, test.positions(), diagonal);
    report.seconds_mesh = SecondsSince(phase);
    if (context.IsCancelled()) return CancelledError("compare cancelled after the mesh distances");
  }

  phase = Clock::now();
  if (report.mode == CompareMode::kCompact) {
    report.compact = CompareCompact(original_tree, original.positions(), test, original_to_test);
  } else {
    auto refined = CompareRefined(original.positions(), test.positions(), options.refined);
    if (!refined.ok()) return refined.status().WithContext("refined comparison");
    report.refined = std::move(refined).value();
  }
  report.seconds_mode = SecondsSince(phase);
  context.Report(Phase::kAnalyze, 3, 3);
  report.seconds_total = SecondsSince(start);
  return report;
}

void IntoOriginalFrame(const Vec3d& original_origin, PointBatch& test, const Vec3d& test_origin,
                       TriangleMesh* mesh) {
  Rebase(test.positions(), test_origin, original_origin);
  if (mesh != nullptr) Rebase(mesh->vertices, Vec3d::Zero(), original_origin);
}

}  // namespace pcm
