#include "core/refine/refine_round.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/refine/local_surface.h"
#include "core/refine/loop_rules.h"
#include "core/refine/tiled_refine.h"

namespace pcm::refine_internal {
namespace {

constexpr size_t kChunkLeaves = 1024;     // leaves per parallel task
constexpr float kSameSurfaceDot = 0.9f;   // normals within about 25° belong to one face
constexpr float kAlongCreaseSin = 0.34f;  // a spoke within 20° of a crease runs along it
constexpr double kMaxOffSpoke = 0.5;      // how far from its spoke's midpoint a new point may go
constexpr double kMaxProjection = 0.2;    // ... and projection may move it, in spoke lengths
// ... and off the surface the spoke's ends lie on: a chord's sagitta s² / 8R stays below 0.1 s
// down to radii of curvature of 1.25 spokes.
constexpr double kMaxSagitta = 0.1;
constexpr float kMinNormalAgreement = 0.8f;  // cos 37°: the fitted normal against the spoke's

bool IsSharp(Feature f) { return f != Feature::kFlat; }

// Runs body(chunk, leaf begin, leaf end) over fixed chunks of leaves, in parallel; results that
// depend on the chunking only through fixed chunk bounds stay independent of the thread count.
// Once the context is cancelled the chunks not yet started are skipped, and so is the result:
// CANCELLED naming `doing`.
template <typename Body>
Status ForLeafChunks(size_t leaves, const JobContext& context, const char* doing, Body body) {
  const size_t chunks = (leaves + kChunkLeaves - 1) / kChunkLeaves;
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    if (context.IsCancelled()) return;
    body(c, c * kChunkLeaves, std::min(leaves, (c + 1) * kChunkLeaves));
  });
  if (context.IsCancelled()) return CancelledError(std::string("refine cancelled while ") + doing);
  return Status::Ok();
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

// θ of docs/algorithms.md §4 for the sector of sharp vertex v's fan that holds w: its triangles k
// are the closed gaps between the sharp ring points bounding it. π/3 (a regular crease) when v's
// fan does not show its crease.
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

// The leaves whose points get fans: the own leaves and those adjacent to them, ascending.
std::vector<uint32_t> LeavesToFan(const RoundView& view) {
  if (!view.fan_leaves.empty()) return {view.fan_leaves.begin(), view.fan_leaves.end()};
  const auto count = static_cast<uint32_t>(view.tree.leaves().size());
  if (view.own_begin == 0 && view.own_end == count) {
    std::vector<uint32_t> all(count);
    for (uint32_t i = 0; i < count; ++i) all[i] = i;
    return all;
  }
  std::vector<uint8_t> wanted(count, 0);
  std::vector<uint32_t> adjacent;
  for (uint32_t i = view.own_begin; i < view.own_end; ++i) {
    wanted[i] = 1;
    view.tree.Adjacent(i, adjacent);
    for (const uint32_t j : adjacent) wanted[j] = 1;
  }
  std::vector<uint32_t> leaves;
  for (uint32_t i = 0; i < count; ++i) {
    if (wanted[i]) leaves.push_back(i);
  }
  return leaves;
}

Cloud CloudOf(const RoundView& view) { return {view.positions, view.normals, view.features}; }

}  // namespace

namespace {
constexpr float kUnitToFloatPrecision = 1e-4f;
}  // namespace

Status PrepareCloud(PointBatch& cloud) {
  if (!cloud.attributes().normals) {
    return FailedPreconditionError(
        "the cloud has no normals: refine needs the oriented normals pcm simplify writes (run "
        "`pcm simplify IN OUT --rate 1` to add them)");
  }
  if (!cloud.attributes().features) {
    PointBatch tagged(Attributes{.normals = true, .features = true});
    tagged.Reserve(cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      tagged.Append(cloud.positions()[i], cloud.normals()[i], Feature::kFlat);
    }
    cloud = std::move(tagged);
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    Vec3f& n = cloud.normals()[i];
    const float length = n.norm();
    if (!(std::abs(length - 1) <= kUnitNormalTolerance)) {
      const Vec3f& p = cloud.positions()[i];
      return InvalidArgumentError(
          "the normal of the point at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
          ", " + std::to_string(p.z()) + ") has length " + std::to_string(length) +
          ": normals must be unit vectors (lengths within 5 % of 1 are renormalised)");
    }
    // Unit to float precision stays as it is, so that preparing a cloud twice (each round of a
    // tiled refinement) changes nothing.
    if (std::abs(length - 1) > kUnitToFloatPrecision) n /= length;
  }
  return Status::Ok();
}

uint32_t RoundView::FirstOwnPoint() const {
  return own_begin < own_end ? tree.leaves()[own_begin].begin : 0;
}

uint32_t RoundView::EndOwnPoint() const {
  if (own_begin >= own_end) return 0;
  const Leaf& last = tree.leaves()[own_end - 1];
  return last.begin + last.count;
}

Result<RoundFans> BuildRoundFans(const RoundView& view, const FanOptions& options,
                                 const JobContext& context) {
  const auto leaves = view.tree.leaves();
  const Cloud cloud = CloudOf(view);
  RoundFans out;
  out.fans.resize(view.positions.size());
  out.surfaces.resize(view.positions.size());
  const std::vector<uint32_t> to_fan = LeavesToFan(view);
  struct Scratch {
    std::vector<uint32_t> adjacent, candidates;
    FanBuilder builder;
    std::vector<Vec3d> fit_points;
  };
  tbb::enumerable_thread_specific<Scratch> scratches([&] {
    return Scratch{{}, {}, FanBuilder(options), {}};
  });
  PCM_RETURN_IF_ERROR(
      ForLeafChunks(to_fan.size(), context, "building fans", [&](size_t, size_t begin, size_t end) {
        Scratch& s = scratches.local();
        for (size_t k = begin; k < end; ++k) {
          // A fan's candidates: its leaf's points and the adjacent leaves'.
          const uint32_t i = to_fan[k];
          s.candidates.clear();
          auto add = [&](const Leaf& l) {
            for (uint32_t p = l.begin; p < l.begin + l.count; ++p) s.candidates.push_back(p);
          };
          add(leaves[i]);
          view.tree.Adjacent(i, s.adjacent);
          for (const uint32_t j : s.adjacent) add(leaves[j]);
          for (uint32_t c = leaves[i].begin; c < leaves[i].begin + leaves[i].count; ++c) {
            out.fans[c] =
                s.builder.Build(c, view.positions, view.normals, view.features, s.candidates);
            out.surfaces[c] = FitAround(cloud, c, s.builder.nearest(), s.fit_points);
          }
        }
      }));

  const uint32_t first = view.FirstOwnPoint(), end = view.EndOwnPoint();
  out.first_spoke.assign(end - first + 1, 0);
  const std::span<const Fan> fans = out.fans;
  tbb::parallel_for(first, end, [&](uint32_t c) {
    uint32_t spokes = 0;
    for (int k = 0; k < fans[c].size; ++k) spokes += MakesSpoke(c, fans[c].ring[k], fans);
    out.first_spoke[c - first + 1] = spokes;
  });
  for (size_t c = 0; c + 1 < out.first_spoke.size(); ++c) {
    out.first_spoke[c + 1] += out.first_spoke[c];
  }
  return out;
}

std::vector<float> SpokeLengths(const RoundView& view, const RoundFans& fans) {
  std::vector<float> lengths(fans.spokes());
  const uint32_t first = view.FirstOwnPoint();
  const std::span<const Fan> all = fans.fans;
  tbb::parallel_for(first, view.EndOwnPoint(), [&](uint32_t c) {
    uint64_t e = fans.first_spoke[c - first];
    for (int k = 0; k < all[c].size; ++k) {
      const uint32_t p = all[c].ring[k];
      if (MakesSpoke(c, p, all)) lengths[e++] = (view.positions[p] - view.positions[c]).norm();
    }
  });
  return lengths;
}

SpokeCut LongestSpokesCut(std::span<const float> lengths, uint64_t needed) {
  assert(needed >= 1 && needed < lengths.size());
  std::vector<float> sorted(lengths.begin(), lengths.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(needed - 1),
                   sorted.end(), std::greater<float>());
  SpokeCut cut;
  cut.threshold = sorted[needed - 1];
  uint64_t above = 0;
  for (const float l : lengths) above += l > cut.threshold;
  cut.ties = needed - above;
  return cut;
}

std::vector<uint8_t> KeptSpokes(std::span<const float> lengths, const SpokeCut& cut) {
  std::vector<uint8_t> keep(lengths.size(), 0);
  uint64_t ties = cut.ties;
  for (size_t e = 0; e < lengths.size(); ++e) {
    keep[e] = lengths[e] > cut.threshold || (lengths[e] == cut.threshold && ties > 0 && ties--);
  }
  return keep;
}

Result<double> MakeRoundPoints(const RoundView& view, const RoundFans& fans,
                               std::span<const uint8_t> keep, std::span<Vec3f> positions,
                               std::span<Vec3f> normals, std::span<Feature> features,
                               const JobContext& context, std::span<float> moved_each) {
  const Cloud cloud = CloudOf(view);
  const auto leaves = view.tree.leaves();
  const uint32_t first = view.FirstOwnPoint();
  const std::span<const Fan> all = fans.fans;
  // Where each kept spoke's point goes, when only some are kept.
  std::vector<uint64_t> slot;
  if (!keep.empty()) {
    slot.resize(keep.size());
    uint64_t at = 0;
    for (size_t e = 0; e < keep.size(); ++e) slot[e] = keep[e] ? at++ : 0;
  }
  const size_t own = view.own_end - view.own_begin;
  std::vector<double> moved((own + kChunkLeaves - 1) / kChunkLeaves, 0.0);
  PCM_RETURN_IF_ERROR(
      ForLeafChunks(own, context, "adding points", [&](size_t chunk, size_t begin, size_t end) {
        SpokeMaker maker(cloud, all, fans.surfaces);
        for (size_t i = view.own_begin + begin; i < view.own_begin + end; ++i) {
          for (uint32_t c = leaves[i].begin; c < leaves[i].begin + leaves[i].count; ++c) {
            uint64_t e = fans.first_spoke[c - first];
            for (int k = 0; k < all[c].size; ++k) {
              if (!MakesSpoke(c, all[c].ring[k], all)) continue;
              const uint64_t spoke = e++;
              if (!keep.empty() && !keep[spoke]) continue;
              const NewPoint made = maker.Make(c, k);
              const uint64_t at = keep.empty() ? spoke : slot[spoke];
              positions[at] = made.position;
              normals[at] = made.normal;
              features[at] = made.feature;
              if (!moved_each.empty()) moved_each[at] = made.moved;
              moved[chunk] += made.moved;
            }
          }
        }
      }));
  double sum = 0;
  for (const double m : moved) sum += m;
  return sum;
}

Cube RoundCube(const Box3f& box, double previous_leaf_side) {
  Cube cube = Cube::Around(box, kRoundMargin);
  const double shift = RefineRoundShift(previous_leaf_side);
  if (shift > 0) {
    cube.min -= Vec3d::Constant(shift);
    cube.side += shift;
  }
  return cube;
}

void CountLeafLevels(std::span<const Leaf> leaves, LeafLevels& levels) {
  for (const Leaf& l : leaves) ++levels[l.key.level()];
}

double MedianLeafSide(const Cube& root, const LeafLevels& levels) {
  uint64_t total = 0;
  for (const uint64_t n : levels) total += n;
  if (total == 0) return 0;
  // The level of the element at index total / 2 once sorted.
  uint64_t seen = 0;
  for (int level = 0; level <= kMaxOctreeDepth; ++level) {
    seen += levels[level];
    if (seen > total / 2) return root.CellSide(level);
  }
  return 0;
}

}  // namespace pcm::refine_internal

namespace pcm {

double RefineRoundShift(double previous_leaf_side) {
  return previous_leaf_side > 0 ? refine_internal::kShiftOfLeaf * previous_leaf_side : 0;
}

}  // namespace pcm
