#include "core/refine/refine.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/geometry/box.h"
#include "core/octree/octree.h"
#include "core/refine/local_surface.h"
#include "core/refine/loop_rules.h"

namespace pcm {
namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kChunkLeaves = 1024;     // leaves per parallel task
constexpr int kSurfacePoints = 16;        // neighbours a local surface is fitted to
constexpr float kSameSurfaceDot = 0.9f;   // normals within about 25° belong to one face
constexpr float kAlongCreaseSin = 0.34f;  // a spoke within 20° of a crease runs along it
constexpr double kShiftOfLeaf = 0.4;      // §4: shift the cube by leaf / 3 .. leaf / 2
constexpr double kMaxOffSpoke = 0.5;      // how far from its spoke's midpoint a new point may go
constexpr double kMaxProjection = 0.2;    // ... and projection may move it, in spoke lengths
// ... and off the surface the spoke's ends lie on: a chord's sagitta s² / 8R stays below 0.1 s
// down to radii of curvature of 1.25 spokes.
constexpr double kMaxSagitta = 0.1;
constexpr float kMinNormalAgreement = 0.8f;  // cos 37°: the fitted normal against the spoke's

bool IsSharp(Feature f) { return f != Feature::kFlat; }

// One round's tree and the candidates of each leaf: its points and its adjacent leaves'.
class Neighbourhoods {
 public:
  explicit Neighbourhoods(const Octree& octree) : octree_(octree) {}
  // Fills `out` with the point indices around leaf `leaf`.
  void Gather(uint32_t leaf, std::vector<uint32_t>& adjacent, std::vector<uint32_t>& out) const {
    const auto leaves = octree_.leaves();
    out.clear();
    auto add = [&](const Leaf& l) {
      for (uint32_t p = l.begin; p < l.begin + l.count; ++p) out.push_back(p);
    };
    add(leaves[leaf]);
    octree_.Adjacent(leaf, adjacent);
    for (uint32_t j : adjacent) add(leaves[j]);
  }

 private:
  const Octree& octree_;
};

// Runs body(leaf begin, leaf end) over fixed chunks of leaves, in parallel; results that depend
// on the chunking only through fixed chunk bounds stay independent of the thread count.
template <typename Body>
void ForLeafChunks(size_t leaves, Body body) {
  const size_t chunks = (leaves + kChunkLeaves - 1) / kChunkLeaves;
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    body(c, c * kChunkLeaves, std::min(leaves, (c + 1) * kChunkLeaves));
  });
}

// Whether the fan of `c` takes the new point on its spoke to `p`: each undirected spoke once,
// from the smaller index when both fans hold it.
bool MakesSpoke(uint32_t c, uint32_t p, std::span<const Fan> fans) {
  return c < p || fans[p].Find(c) < 0;
}

struct Cloud {
  std::span<const Vec3f> positions;
  std::span<const Vec3f> normals;
  std::span<const Feature> features;
  Vec3d At(uint32_t i) const { return positions[i].cast<double>(); }
};

// The sharp-tagged ring point of `centre`'s fan lying most opposite to `away` (at least 120°
// from it): the crease's next point beyond the centre. -1 when there is none.
int64_t CreaseNeighbourOpposite(const Cloud& cloud, const Fan& fan, uint32_t centre,
                                uint32_t away) {
  const Vec3f c = cloud.positions[centre];
  const Vec3f back = (c - cloud.positions[away]).normalized();
  int64_t best = -1;
  float best_cos = 0.5f;
  for (int k = 0; k < fan.size; ++k) {
    const uint32_t q = fan.ring[k];
    if (q == away || !IsSharp(cloud.features[q])) continue;
    const float cos = (cloud.positions[q] - c).normalized().dot(back);
    if (cos > best_cos) best = q, best_cos = cos;
  }
  return best;
}

// θ of ALGORITHMS.md §4 for the sector of sharp vertex v's fan that holds w: its triangles k are
// the closed gaps between the sharp ring points bounding it. π/3 (a regular crease) when v's fan
// does not show its crease.
double SectorThetaAt(const Cloud& cloud, std::span<const Fan> fans, uint32_t v, uint32_t w) {
  const Fan& fan = fans[v];
  const int at = fan.Find(w);
  int sharp_count = 0;
  for (int k = 0; k < fan.size; ++k) sharp_count += IsSharp(cloud.features[fan.ring[k]]);
  if (at < 0 || sharp_count < 2 || IsSharp(cloud.features[w])) return std::numbers::pi / 3;
  int before = at, after = at;
  while (!IsSharp(cloud.features[fan.ring[before]])) before = (before + fan.size - 1) % fan.size;
  while (!IsSharp(cloud.features[fan.ring[after]])) after = (after + 1) % fan.size;
  int triangles = 0;
  for (int k = before; k != after; k = (k + 1) % fan.size) triangles += !fan.GapOpen(k);
  if (triangles == 0) return std::numbers::pi / 3;
  const bool corner = cloud.features[v] == Feature::kCorner;
  double alpha = 0;
  if (corner) {
    const Vec3d c = cloud.At(v);
    alpha = std::acos(std::clamp((cloud.At(fan.ring[before]) - c)
                                     .normalized()
                                     .dot((cloud.At(fan.ring[after]) - c).normalized()),
                                 -1.0, 1.0));
  }
  return SectorTheta(triangles, corner, alpha, /*concave=*/false);
}

// A new point and how far projection moved it.
struct NewPoint {
  Vec3f position;
  Vec3f normal;
  Feature feature;
  float moved = 0;
};

// A point's local surface (LocalSurface::FromCoefficients), fitted once in the fan pass.
struct StoredSurface {
  std::array<float, 6> coefficients{};
};

// Fits the surface around point c to c and its nearest points on the same face (normals within
// about 25°), from the fan builder's last nearest candidates.
StoredSurface FitAround(const Cloud& cloud, uint32_t c, std::span<const FanBuilder::Near> nearest,
                        std::vector<Vec3d>& points) {
  const Vec3f normal = cloud.normals[c];
  points.assign(1, cloud.At(c));
  for (const FanBuilder::Near& q : nearest) {
    if (cloud.normals[q.index].dot(normal) >= kSameSurfaceDot) points.push_back(cloud.At(q.index));
  }
  const LocalSurface fitted = LocalSurface::Fit(cloud.At(c), normal.cast<double>(), points);
  StoredSurface stored;
  for (int k = 0; k < 6; ++k) stored.coefficients[k] = static_cast<float>(fitted.coefficients()[k]);
  return stored;
}

// Makes the new points of one round for the spokes of one chunk's points.
class SpokeMaker {
 public:
  SpokeMaker(const Cloud& cloud, std::span<const Fan> fans, std::span<const StoredSurface> surfaces)
      : cloud_(cloud), fans_(fans), surfaces_(surfaces) {}

  // The new point on spoke (c, ring[k]) of c's fan, with `candidates` around c.
  NewPoint Make(uint32_t c, int k) {
    const Fan& fan = fans_[c];
    const uint32_t p = fan.ring[k];
    const Vec3d pc = cloud_.At(c), pp = cloud_.At(p);
    const uint32_t ia = fan.ring[(k + fan.size - 1) % fan.size], ib = fan.ring[(k + 1) % fan.size];
    const bool sharp_c = IsSharp(cloud_.features[c]), sharp_p = IsSharp(cloud_.features[p]);
    const Vec3f nc = cloud_.normals[c];
    Vec3f np = cloud_.normals[p];
    if (np.dot(nc) < 0) np = -np;
    // Between two flat points, an opposite vertex on another face (past a crease) would pull the
    // new point off this face: such an edge is split as a boundary edge is.
    auto usable = [&](uint32_t q) {
      return sharp_c || sharp_p || std::abs(cloud_.normals[q].dot(nc)) >= kSameSurfaceDot;
    };
    const bool has_a = !fan.GapOpen((k + fan.size - 1) % fan.size) && usable(ia);
    const bool has_b = !fan.GapOpen(k) && usable(ib);
    const Vec3d a = cloud_.At(ia), b = cloud_.At(ib);

    if (sharp_c && sharp_p && AlongCrease(c, p)) return CreasePoint(c, p);
    Vec3d q;
    uint32_t base = c;  // the flat end: the local surface is fitted around it
    if (sharp_c != sharp_p && has_a && has_b) {
      const uint32_t v = sharp_c ? c : p, w = sharp_c ? p : c;
      q = CreaseAdjacentEdgePoint(cloud_.At(v), cloud_.At(w), a, b,
                                  SectorThetaAt(cloud_, fans_, v, w));
      base = w;
    } else if (has_a && has_b) {
      q = LoopEdgePoint(pc, pp, a, b);
      if (sharp_c) base = p;
    } else {
      q = MidEdgePoint(pc, pp);
      if (sharp_c) base = p;
    }
    const LocalSurface surface = SurfaceAround(base);
    // Projection corrects the stencil by about spoke² / 8R. A fit that moves a point further or
    // tilts it away from its spoke's normals (one-sided beside a crease, across a thin part) is
    // not trusted: then the spoke's midpoint is projected instead, or kept as it is.
    const Vec3f spoke_normal = (nc + np).normalized();
    const double spoke = (pp - pc).norm();
    const Vec3d mid = MidEdgePoint(pc, pp);
    NewPoint out;
    auto try_project = [&](const Vec3d& from) {
      const Vec3d on = surface.Project(from);
      const Vec3f normal = surface.NormalAt(on).cast<float>();
      const Vec3d off = on - mid;
      const bool trusted = (on - from).norm() <= kMaxProjection * spoke &&
                           off.norm() <= kMaxOffSpoke * spoke &&
                           std::abs(off.dot(spoke_normal.cast<double>())) <= kMaxSagitta * spoke &&
                           normal.allFinite() && normal.dot(spoke_normal) >= kMinNormalAgreement;
      if (trusted) out.normal = normal;
      return trusted ? std::optional<Vec3d>(on) : std::nullopt;
    };
    std::optional<Vec3d> projected = try_project(q);
    if (!projected) projected = try_project(mid);
    if (!projected) out.normal = spoke_normal;
    const Vec3d on = projected.value_or(mid);
    out.position = on.cast<float>();
    out.feature = Feature::kFlat;
    out.moved = static_cast<float>((on - q).norm());
    return out;
  }

 private:
  bool AlongCrease(uint32_t c, uint32_t p) const {
    const Vec3f e = (cloud_.positions[p] - cloud_.positions[c]).normalized();
    return std::abs(e.dot(cloud_.normals[c])) < kAlongCreaseSin &&
           std::abs(e.dot(cloud_.normals[p])) < kAlongCreaseSin;
  }

  // On a crease spoke: the four-point rule along the crease (9/16, 9/16, -1/16, -1/16), which
  // keeps a curved crease curved, or the midpoint without crease neighbours beyond c and p.
  NewPoint CreasePoint(uint32_t c, uint32_t p) const {
    const Vec3d pc = cloud_.At(c), pp = cloud_.At(p);
    Vec3d q = MidEdgePoint(pc, pp);
    const int64_t before = CreaseNeighbourOpposite(cloud_, fans_[c], c, p);
    const int64_t after = CreaseNeighbourOpposite(cloud_, fans_[p], p, c);
    const double spoke = (pp - pc).norm();
    auto near = [&](int64_t q, const Vec3d& from) {
      return q >= 0 && (cloud_.At(static_cast<uint32_t>(q)) - from).norm() < 2 * spoke;
    };
    if (near(before, pc) && near(after, pp)) {
      q = 0.5625 * (pc + pp) - 0.0625 * (cloud_.At(static_cast<uint32_t>(before)) +
                                         cloud_.At(static_cast<uint32_t>(after)));
    }
    NewPoint out;
    out.position = q.cast<float>();
    Vec3f np = cloud_.normals[p];
    if (np.dot(cloud_.normals[c]) < 0) np = -np;
    out.normal = (cloud_.normals[c] + np).normalized();
    out.feature = Feature::kCrease;
    return out;
  }

  // The surface fitted around `base` in the fan pass.
  LocalSurface SurfaceAround(uint32_t base) const {
    return LocalSurface::FromCoefficients(cloud_.At(base), cloud_.normals[base].cast<double>(),
                                          surfaces_[base].coefficients.data());
  }

  const Cloud& cloud_;
  std::span<const Fan> fans_;
  std::span<const StoredSurface> surfaces_;
};

Vec3d Extent(std::span<const Vec3f> positions) {
  const Box3f box = BoundingBox(positions);
  return (box.max - box.min).cast<double>();
}

// The cube for round `round`: around the cloud and, after the first, shifted by 0.4 of a typical
// leaf's side (its side grown as much, so no point falls outside).
Cube RoundCube(std::span<const Vec3f> positions, int round, double leaf_side) {
  Cube cube = Cube::Around(BoundingBox(positions), 1e-3);
  if (round > 0 && leaf_side > 0) {
    const double shift = kShiftOfLeaf * leaf_side;
    cube.min -= Vec3d::Constant(shift);
    cube.side += shift;
  }
  return cube;
}

// The side of the median leaf's cell: the typical leaf size of a tree.
double MedianLeafSide(const Octree& octree) {
  std::vector<uint8_t> levels;
  levels.reserve(octree.leaves().size());
  for (const Leaf& l : octree.leaves()) levels.push_back(static_cast<uint8_t>(l.key.level()));
  if (levels.empty()) return 0;
  std::nth_element(levels.begin(), levels.begin() + levels.size() / 2, levels.end());
  return octree.root().CellSide(levels[levels.size() / 2]);
}

// The spokes a round keeps when it has more than it needs: the longest first (they span the
// widest gaps), ties in spoke order. `lengths` holds every spoke's length in spoke order.
std::vector<uint8_t> LongestSpokes(std::span<const float> lengths, uint64_t needed) {
  std::vector<uint8_t> keep(lengths.size(), 1);
  if (needed >= lengths.size()) return keep;
  std::vector<float> sorted(lengths.begin(), lengths.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(needed - 1),
                   sorted.end(), std::greater<float>());
  const float threshold = needed > 0 ? sorted[needed - 1] : std::numeric_limits<float>::max();
  std::vector<float>().swap(sorted);
  uint64_t above = 0;
  for (float l : lengths) above += l > threshold;
  uint64_t ties = needed - above;
  for (size_t e = 0; e < lengths.size(); ++e) {
    keep[e] = lengths[e] > threshold || (lengths[e] == threshold && ties > 0 && ties--);
  }
  return keep;
}

// One round: fans on this round's octree, then a new point on each spoke (or the `needed`
// longest spokes when the round has more). Appends them to `cloud`.
Status RefineRoundOnce(PointBatch& cloud, int round, double& leaf_side, uint64_t needed,
                       const RefineOptions& options, RefineStats& stats, double& moved_sum,
                       const JobContext& context) {
  const Octree octree = Octree::Build(cloud, RoundCube(cloud.positions(), round, leaf_side),
                                      OctreeOptions{.leaf_capacity = options.leaf_capacity});
  leaf_side = MedianLeafSide(octree);
  const Neighbourhoods around(octree);
  const Cloud view{cloud.positions(), cloud.normals(), cloud.features()};
  const auto leaves = octree.leaves();
  if (context.IsCancelled()) return CancelledError("refine cancelled while building the octree");

  // Pass 1: every point's fan.
  std::vector<Fan> fans(cloud.size());
  std::vector<StoredSurface> surfaces(cloud.size());
  struct Scratch {
    std::vector<uint32_t> adjacent, candidates;
    FanBuilder builder;
    std::vector<Vec3d> fit_points;
  };
  tbb::enumerable_thread_specific<Scratch> scratches([&] {
    return Scratch{{}, {}, FanBuilder(options.fan), {}};
  });
  ForLeafChunks(leaves.size(), [&](size_t, size_t begin, size_t end) {
    Scratch& s = scratches.local();
    for (size_t i = begin; i < end; ++i) {
      around.Gather(static_cast<uint32_t>(i), s.adjacent, s.candidates);
      for (uint32_t c = leaves[i].begin; c < leaves[i].begin + leaves[i].count; ++c) {
        fans[c] = s.builder.Build(c, view.positions, view.normals, view.features, s.candidates);
        surfaces[c] = FitAround(view, c, s.builder.nearest(), s.fit_points);
      }
    }
  });
  if (context.IsCancelled()) return CancelledError("refine cancelled while building fans");

  // Pass 2: the spokes, numbered in point order; their lengths when only some are kept.
  std::vector<uint64_t> first_spoke(cloud.size() + 1, 0);
  tbb::parallel_for(uint32_t{0}, static_cast<uint32_t>(cloud.size()), [&](uint32_t c) {
    uint32_t spokes = 0;
    for (int k = 0; k < fans[c].size; ++k) spokes += MakesSpoke(c, fans[c].ring[k], fans);
    first_spoke[c + 1] = spokes;
  });
  for (size_t c = 0; c < cloud.size(); ++c) first_spoke[c + 1] += first_spoke[c];
  const uint64_t spokes = first_spoke.back();
  std::vector<uint8_t> keep;
  if (spokes > needed) {
    std::vector<float> lengths(spokes);
    tbb::parallel_for(uint32_t{0}, static_cast<uint32_t>(cloud.size()), [&](uint32_t c) {
      uint64_t e = first_spoke[c];
      for (int k = 0; k < fans[c].size; ++k) {
        const uint32_t p = fans[c].ring[k];
        if (MakesSpoke(c, p, fans)) lengths[e++] = (view.positions[p] - view.positions[c]).norm();
      }
    });
    keep = LongestSpokes(lengths, needed);
  }
  const uint64_t added = spokes > needed ? needed : spokes;

  // Pass 3: the new points, each written at its place in spoke order. The cloud's capacity was
  // reserved for the target, so growing it leaves `view` valid.
  std::vector<uint64_t> slot;  // where each kept spoke's point goes, when only some are kept
  if (!keep.empty()) {
    slot.resize(spokes);
    uint64_t at = 0;
    for (uint64_t e = 0; e < spokes; ++e) slot[e] = keep[e] ? at++ : 0;
  }
  const size_t before = cloud.size();
  cloud.Resize(before + added);
  assert(cloud.positions().data() == view.positions.data());
  const auto positions = cloud.positions().subspan(before);
  const auto normals = cloud.normals().subspan(before);
  const auto features = cloud.features().subspan(before);
  std::vector<double> moved((leaves.size() + kChunkLeaves - 1) / kChunkLeaves, 0.0);
  ForLeafChunks(leaves.size(), [&](size_t chunk, size_t begin, size_t end) {
    SpokeMaker maker(view, fans, surfaces);
    for (size_t i = begin; i < end; ++i) {
      for (uint32_t c = leaves[i].begin; c < leaves[i].begin + leaves[i].count; ++c) {
        uint64_t e = first_spoke[c];
        for (int k = 0; k < fans[c].size; ++k) {
          if (!MakesSpoke(c, fans[c].ring[k], fans)) continue;
          const uint64_t spoke = e++;
          if (!keep.empty() && !keep[spoke]) continue;
          const NewPoint made = maker.Make(c, k);
          const uint64_t at = keep.empty() ? spoke : slot[spoke];
          positions[at] = made.position;
          normals[at] = made.normal;
          features[at] = made.feature;
          moved[chunk] += made.moved;
        }
      }
    }
  });
  if (context.IsCancelled()) return CancelledError("refine cancelled while adding points");
  stats.rounds.push_back({before, spokes, added});
  for (const Feature f : features) ++stats.added_by_feature[static_cast<int>(f)];
  for (const double m : moved) moved_sum += m;
  return Status::Ok();
}

}  // namespace

Status ValidateRefineOptions(const RefineOptions& options) {
  const int given =
      options.factor.has_value() + options.target_points.has_value() + options.rate.has_value();
  if (given != 1) {
    return InvalidArgumentError("give exactly one of factor, target points and rate");
  }
  if (options.factor && !(*options.factor >= 1 && std::isfinite(*options.factor))) {
    return InvalidArgumentError("factor " + std::to_string(*options.factor) +
                                " must be at least 1: refinement only adds points");
  }
  if (options.rate && !(*options.rate > 0 && std::isfinite(*options.rate))) {
    return InvalidArgumentError("rate " + std::to_string(*options.rate) +
                                " must be positive: it is output points / original points");
  }
  if (options.leaf_capacity < 4) {
    return InvalidArgumentError("leaf capacity " + std::to_string(options.leaf_capacity) +
                                " must be at least 4");
  }
  if (options.max_rounds < 1) return InvalidArgumentError("max rounds must be at least 1");
  return Status::Ok();
}

Result<uint64_t> RefineTarget(const RefineOptions& options, uint64_t input_points) {
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(options));
  uint64_t target = 0;
  if (options.factor) {
    target = static_cast<uint64_t>(std::llround(*options.factor * double(input_points)));
  } else if (options.target_points) {
    target = *options.target_points;
  } else {
    if (!options.original_points) {
      return InvalidArgumentError(
          "rate needs the original point count, which this file does not record (a `pcm "
          "original_points N` header comment, written by pcm simplify): give --factor or "
          "--target-points instead");
    }
    target = static_cast<uint64_t>(std::llround(*options.rate * double(*options.original_points)));
  }
  if (target < input_points) {
    return InvalidArgumentError("the target of " + std::to_string(target) +
                                " points is below the input's " + std::to_string(input_points) +
                                ": refinement only adds points");
  }
  return target;
}

Result<RefineResult> Refine(PointBatch cloud, const RefineOptions& options,
                            const JobContext& context) {
  const auto start = Clock::now();
  if (cloud.empty()) return InvalidArgumentError("the cloud has no points");
  if (!cloud.attributes().normals) {
    return FailedPreconditionError(
        "the cloud has no normals: refine needs the oriented normals pcm simplify writes (run "
        "`pcm simplify IN OUT --rate 1` to add them)");
  }
  PCM_ASSIGN_OR_RETURN(const uint64_t target, RefineTarget(options, cloud.size()));
  if (target >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
  }
  if (!cloud.attributes().features) {
    PointBatch tagged(Attributes{.normals = true, .features = true});
    tagged.Reserve(cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      tagged.Append(cloud.positions()[i], cloud.normals()[i], Feature::kFlat);
    }
    cloud = std::move(tagged);
  }
  for (const Vec3f& n : cloud.normals()) {
    if (!(std::abs(n.squaredNorm() - 1) < 1e-2f)) {
      return InvalidArgumentError("the cloud's normals must be unit vectors");
    }
  }

  cloud.Reserve(target);  // rounds grow the cloud in place (RefineRoundOnce)
  RefineResult result;
  RefineStats& stats = result.stats;
  stats.input_points = cloud.size();
  stats.target_points = target;
  stats.input_extent = Extent(cloud.positions());
  const double diagonal = stats.input_extent.norm();
  double leaf_side = 0, moved_sum = 0;
  for (int round = 0; round < options.max_rounds && cloud.size() < target; ++round) {
    context.Report(Phase::kRefine, cloud.size(), target);
    PCM_RETURN_IF_ERROR(RefineRoundOnce(cloud, round, leaf_side, target - cloud.size(), options,
                                        stats, moved_sum, context));
    if (stats.rounds.back().added == 0) break;
  }
  context.Report(Phase::kRefine, cloud.size(), target);
  stats.output_points = cloud.size();
  if (stats.output_points < target) {
    stats.target_reached = false;
    stats.shortfall = "reached " + std::to_string(stats.output_points) + " of " +
                      std::to_string(target) + " points in " + std::to_string(stats.rounds.size()) +
                      " rounds: the fans found no more spokes to split";
  }
  stats.output_extent = Extent(cloud.positions());
  for (int k = 0; k < 3; ++k) {
    if (stats.input_extent[k] <= 0) continue;
    const double change = stats.output_extent[k] / stats.input_extent[k] - 1;
    if (std::abs(change) > std::abs(stats.extent_change)) stats.extent_change = change;
  }
  const uint64_t added = stats.output_points - stats.input_points;
  stats.mean_projection = added > 0 && diagonal > 0 ? moved_sum / double(added) / diagonal : 0;
  result.points = std::move(cloud);
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace pcm
