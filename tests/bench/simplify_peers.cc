#include "tests/bench/simplify_peers.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/grid_simplify_point_set.h>
#include <CGAL/hierarchy_simplify_point_set.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "core/geometry/box.h"
#include "core/text/grouped.h"

namespace pcm::bench {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalPoint = Kernel::Point_3;

// PCL's cell of every point, as one key: the cell indices less those of the bounding-box minimum,
// 21 bits each, z the most significant (PCL's leaf index, divb_mul_ = (1, nx, nx ny)). Sorted
// with the point's index, so that each cell's points are together and in input order.
std::vector<std::pair<uint64_t, uint32_t>> SortedCells(std::span<const Vec3f> points, float leaf) {
  assert(leaf > 0);
  const float inverse = 1.0f / leaf;
  const Box3f box = BoundingBox(points);
  const Eigen::Array3f min_cell = (box.min.array() * inverse).floor();
  assert(((box.max.array() * inverse).floor() - min_cell < float(1 << 21)).all());
  std::vector<std::pair<uint64_t, uint32_t>> cells(points.size());
  for (uint32_t i = 0; i < points.size(); ++i) {
    const Eigen::Array3f cell = (points[i].array() * inverse).floor() - min_cell;
    cells[i] = {(uint64_t(cell.z()) << 42) | (uint64_t(cell.y()) << 21) | uint64_t(cell.x()), i};
  }
  std::sort(cells.begin(), cells.end());
  return cells;
}

// Calls visit(begin, end) for every run of one cell in `cells`.
template <typename Visit>
void ForEachCell(const std::vector<std::pair<uint64_t, uint32_t>>& cells, Visit visit) {
  for (size_t begin = 0; begin < cells.size();) {
    size_t end = begin + 1;
    while (end < cells.size() && cells[end].first == cells[begin].first) ++end;
    visit(begin, end);
    begin = end;
  }
}

std::vector<CgalPoint> ToCgal(std::span<const Vec3f> points) {
  std::vector<CgalPoint> out;
  out.reserve(points.size());
  for (const Vec3f& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

// The points before `end`: both CGAL functions reorder their input so that the kept points come
// first and return an iterator to the first removed one (the erase-remove idiom). The points are
// input points, so the conversion back to float is exact.
std::vector<Vec3f> FromCgal(const std::vector<CgalPoint>& points,
                            std::vector<CgalPoint>::const_iterator end) {
  std::vector<Vec3f> out;
  out.reserve(end - points.begin());
  for (auto it = points.begin(); it != end; ++it) {
    out.emplace_back(float(it->x()), float(it->y()), float(it->z()));
  }
  return out;
}

}  // namespace

std::vector<Vec3f> VoxelGridCentroids(std::span<const Vec3f> points, float leaf) {
  const auto cells = SortedCells(points, leaf);
  std::vector<Vec3f> centroids;
  ForEachCell(cells, [&](size_t begin, size_t end) {
    Vec3d sum = Vec3d::Zero();
    for (size_t i = begin; i < end; ++i) sum += points[cells[i].second].cast<double>();
    centroids.push_back((sum / double(end - begin)).cast<float>());
  });
  return centroids;
}

std::vector<Vec3f> UniformSampling(std::span<const Vec3f> points, float leaf) {
  const auto cells = SortedCells(points, leaf);
  const float inverse = 1.0f / leaf;
  std::vector<Vec3f> kept;
  ForEachCell(cells, [&](size_t begin, size_t end) {
    const Vec3f& first = points[cells[begin].second];
    // PCL: (ijk + 0.5) * leaf with ijk the absolute cell, in float.
    const Vec3f centre = (((first.array() * inverse).floor() + 0.5f) * leaf).matrix();
    size_t best = begin;
    float best_sq = (first - centre).squaredNorm();
    for (size_t i = begin + 1; i < end; ++i) {
      const float d_sq = (points[cells[i].second] - centre).squaredNorm();
      if (d_sq < best_sq) best = i, best_sq = d_sq;
    }
    kept.push_back(points[cells[best].second]);
  });
  return kept;
}

std::vector<Vec3f> CgalGridSimplify(std::span<const Vec3f> points, double epsilon) {
  assert(epsilon > 0);
  std::vector<CgalPoint> cgal = ToCgal(points);
  const auto end = CGAL::grid_simplify_point_set(cgal, epsilon);
  return FromCgal(cgal, end);
}

std::vector<Vec3f> CgalHierarchySimplify(std::span<const Vec3f> points, unsigned size,
                                         double variation) {
  assert(!points.empty() && size >= 1 && variation > 0 && variation <= 1.0 / 3);
  std::vector<CgalPoint> cgal = ToCgal(points);
  // No concurrency tag to set: CGAL 5.5 runs this function (and grid_simplify_point_set)
  // sequentially only.
  const auto end = CGAL::hierarchy_simplify_point_set(
      cgal, CGAL::parameters::size(size).maximum_variation(variation));
  return FromCgal(cgal, end);
}

const char* PeerName(Peer peer) {
  switch (peer) {
    case Peer::kVoxelGrid:
      return "voxel grid (PCL)";
    case Peer::kUniformSampling:
      return "uniform sampling (PCL)";
    case Peer::kCgalGrid:
      return "CGAL grid";
    case Peer::kCgalHierarchySize:
      return "CGAL hierarchy (size)";
    case Peer::kCgalHierarchyVariation:
      return "CGAL hierarchy (variation)";
  }
  return "unknown";
}

const char* PeerParameterName(Peer peer) {
  switch (peer) {
    case Peer::kVoxelGrid:
    case Peer::kUniformSampling:
      return "leaf";
    case Peer::kCgalGrid:
      return "epsilon";
    case Peer::kCgalHierarchySize:
      return "size";
    case Peer::kCgalHierarchyVariation:
      return "variation";
  }
  return "unknown";
}

std::vector<Vec3f> RunPeer(Peer peer, std::span<const Vec3f> points, double parameter) {
  switch (peer) {
    case Peer::kVoxelGrid:
      return VoxelGridCentroids(points, float(parameter));
    case Peer::kUniformSampling:
      return UniformSampling(points, float(parameter));
    case Peer::kCgalGrid:
      return CgalGridSimplify(points, parameter);
    case Peer::kCgalHierarchySize:
      return CgalHierarchySimplify(points, unsigned(std::lround(parameter)), 1.0 / 3);
    case Peer::kCgalHierarchyVariation:
      return CgalHierarchySimplify(points, unsigned(points.size()), parameter);
  }
  return {};
}

namespace {

// What the search knows of a peer's parameter: its range, a first value and how the output count
// is expected to fall with it (d log count / d log parameter).
struct ParameterModel {
  double low = 0, high = 0;  // the range searched
  double first = 0;
  double slope = -1;
  bool whole = false;  // a cluster size
};

ParameterModel ModelOf(Peer peer, std::span<const Vec3f> points, size_t target) {
  const double n = double(points.size());
  switch (peer) {
    case Peer::kCgalHierarchySize:
      // Splits halve clusters until they hold at most `size` points: they end between size / 2
      // and size, so about n / (0.7 size) of them.
      return {.low = 1, .high = n, .first = std::clamp(1.4 * n / target, 1.0, n), .whole = true};
    case Peer::kCgalHierarchyVariation:
      // A cluster of a smooth surface has variation ~ (curvature × radius)^2: clusters ~ 1 /
      // variation. The first value is a guess (the bundled models take 1e-4 to 5e-3 at 2 %);
      // NextX's growing steps reach the rest. The range goes far down: on flat faces the
      // variation is the float coordinates' rounding (fandisk at 20 %: 2.5e-12).
      return {.low = 1e-20, .high = 1.0 / 3, .first = 1e-3 * (0.1 * n / target)};
    default: {
      // Cells on a surface: count ~ area / leaf^2, and the area ~ diagonal^2.
      const double diagonal = BoundingBox(points).Diagonal();
      return {.low = 1e-5 * diagonal,
              .high = 2 * diagonal,
              .first = diagonal / std::sqrt(double(target)),
              .slope = -2};
    }
  }
}

struct Probe {
  double x = 0;  // log(parameter)
  double parameter = 0;
  size_t count = 0;
};

std::string ProbeText(Peer peer, const Probe& p) {
  char text[96];
  std::snprintf(text, sizeof text, "%s %.9g gives %s", PeerParameterName(peer), p.parameter,
                Grouped(p.count).c_str());
  return text;
}

// What the search has seen: the latest probes with more and with fewer points than the target
// (a bracket once both are set), and the two latest probes.
struct SearchState {
  std::optional<Probe> more, fewer;
  std::optional<Probe> last, previous;
  int same_end = 0;   // signed: probes in a row that moved the same end of the bracket
  int one_sided = 0;  // probes made before the target was bracketed
};

void Record(SearchState& state, const Probe& probe, size_t target) {
  const bool is_more = probe.count > target;
  const bool continues =
      state.more && state.fewer && (is_more ? state.same_end > 0 : state.same_end < 0);
  state.same_end = continues ? state.same_end + (is_more ? 1 : -1) : (is_more ? 1 : -1);
  (is_more ? state.more : state.fewer) = probe;
  if (!(state.more && state.fewer)) ++state.one_sided;
  state.previous = state.last;
  state.last = probe;
}

// The next log(parameter) to try. In a bracket: the secant of log(count) between its ends, kept
// to the bracket's inner 80 %, or its middle once the same end moved twice in a row (the secant
// is stuck on the other end). Before: a step along the slope of the last two probes (the
// expected slope at first), up to a factor 8 in the parameter, then 64, then 4096 while the
// count stays on one side, so that a flat stretch of the curve is crossed in a few runs without
// overshooting far (the variation of a 1 M point CAD part falls from 1e-3 to 1e-11 between 2 and
// 10 %: 11 runs of 2 to 3 s).
double NextX(const ParameterModel& model, const SearchState& state, size_t target) {
  const double log_target = std::log(double(target));
  if (state.more && state.fewer) {
    const Probe &more = *state.more, &fewer = *state.fewer;
    const double width = fewer.x - more.x;
    if (std::abs(state.same_end) >= 2) return more.x + 0.5 * width;
    const double fall = std::log(double(more.count)) - std::log(double(fewer.count));
    const double t = (std::log(double(more.count)) - log_target) / fall;
    return more.x + std::clamp(t, 0.1, 0.9) * width;
  }
  const Probe& last = *state.last;
  double slope = model.slope;
  if (state.previous && state.previous->count != last.count && state.previous->x != last.x) {
    const double seen = (std::log(double(last.count)) - std::log(double(state.previous->count))) /
                        (last.x - state.previous->x);
    if (seen < 0) slope = std::min(seen, -0.01);
  }
  const double limit = std::log(8.0) * std::exp2(std::min(state.one_sided - 1, 2));
  const double step =
      std::clamp((log_target - std::log(double(last.count))) / slope, -limit, limit);
  return std::clamp(last.x + step, std::log(model.low), std::log(model.high));
}

// The probe at `x`, a cluster size rounded to a whole size not tried yet.
Probe ProbeAt(const ParameterModel& model, const SearchState& state, double x) {
  Probe probe{.x = x, .parameter = std::exp(x)};
  if (model.whole) {
    probe.parameter = std::clamp(std::round(probe.parameter), model.low, model.high);
    if (state.more && probe.parameter <= state.more->parameter) {
      probe.parameter = state.more->parameter + 1;
    }
    if (state.fewer && probe.parameter >= state.fewer->parameter) {
      probe.parameter = state.fewer->parameter - 1;
    }
    probe.x = std::log(probe.parameter);
  }
  return probe;
}

// Whether no parameter is left to try: a bracket of two consecutive sizes or of no width, or
// the next step outside the range. (A count that rises with the parameter somewhere, as grid
// counts may by a few cells, gives an inverted bracket: a continuous search goes on inside it.)
bool Exhausted(const ParameterModel& model, const SearchState& state, double next_x) {
  if (state.more && state.fewer) {
    return model.whole ? state.fewer->parameter - state.more->parameter <= 1
                       : std::abs(state.fewer->x - state.more->x) < 1e-9;
  }
  return next_x == state.last->x;
}

Status MissedStatus(Peer peer, const SearchState& state, size_t target, int runs,
                    double tolerance) {
  char within[48];
  std::snprintf(within, sizeof within, " points within %.3g %% in %d runs", 100 * tolerance, runs);
  std::string message = std::string(PeerName(peer)) + ": no " + PeerParameterName(peer) + " gave " +
                        Grouped(target) + within;
  if (state.more) message += "; " + ProbeText(peer, *state.more);
  if (state.fewer) message += "; " + ProbeText(peer, *state.fewer);
  return OutOfRangeError(message);
}

}  // namespace

PeerRun RunPeerAtCount(Peer peer, std::span<const Vec3f> points, size_t target,
                       const CountSearchOptions& options) {
  assert(!points.empty() && target >= 1 && target <= points.size());
  const auto start = std::chrono::steady_clock::now();
  const ParameterModel model = ModelOf(peer, points, target);
  const double allowed = options.tolerance * double(target);
  auto miss = [&](size_t count) { return std::abs(double(count) - double(target)); };
  PeerRun run;
  SearchState state;
  double x = std::log(model.first);
  while (run.runs < options.max_runs) {
    const Probe probe = ProbeAt(model, state, x);
    std::vector<Vec3f> kept = RunPeer(peer, points, probe.parameter);
    ++run.runs;
    const size_t count = kept.size();
    if (run.runs == 1 || miss(count) < miss(run.points.size())) {
      run.points = std::move(kept);
      run.parameter = probe.parameter;
    }
    if (miss(count) <= allowed) break;
    Record(state, Probe{probe.x, probe.parameter, count}, target);
    x = NextX(model, state, target);
    if (Exhausted(model, state, x)) break;
  }
  if (miss(run.points.size()) > allowed) {
    run.reached = MissedStatus(peer, state, target, run.runs, options.tolerance);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

}  // namespace pcm::bench
