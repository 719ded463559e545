#include "core/simplify/simplify.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/simplify/budget.h"
#include "core/simplify/flat_grid.h"
#include "core/simplify/orientation.h"
#include "core/simplify/tile_analysis.h"

namespace pcm {
namespace {

using simplify_internal::AnalyzeTile;
using simplify_internal::kElsewhere;
using simplify_internal::kNone;
using simplify_internal::LeafSummary;
using simplify_internal::TileAnalysis;
using simplify_internal::TileView;

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool IsFeature(LeafClass c) { return c == LeafClass::kCrease || c == LeafClass::kCorner; }

// Whether a leaf's points are sampled by the flat grid (FlatGridPlan) rather than by its own
// selection: leaves simplified as flat. Only crease and corner leaves take merged leaves.
bool OnFlatGrid(const LeafSummary& s) { return s.merged_into == kNone && !IsFeature(s.acts_as); }

// A tile's points in leaf order, and its subtree of the global octree.
struct SortedTile {
  NodeKey key;
  PointBatch points;
  Octree tree;
  uint64_t first_point = 0;  // global index of its first point
};

// The lower corner and side of a node in finest cells.
struct NodeSpan {
  std::array<uint64_t, 3> lo;
  uint64_t side;
};
NodeSpan SpanOf(NodeKey key) {
  const Cell c = key.cell();
  const int shift = kMaxOctreeDepth - key.level();
  return {{uint64_t{c.x} << shift, uint64_t{c.y} << shift, uint64_t{c.z} << shift},
          uint64_t{1} << shift};
}
// Whether two nodes' closed cubes meet (share a face, an edge or a corner, or overlap).
bool Touches(NodeKey a, NodeKey b) {
  const NodeSpan p = SpanOf(a), q = SpanOf(b);
  for (int k = 0; k < 3; ++k) {
    if (p.lo[k] > q.lo[k] + q.side || q.lo[k] > p.lo[k] + p.side) return false;
  }
  return true;
}

// Where a leaf is: its tile and its index there.
struct LeafPlace {
  uint32_t tile = 0;
  uint32_t leaf = 0;
  friend bool operator<(const LeafPlace& a, const LeafPlace& b) {
    return a.tile < b.tile || (a.tile == b.tile && a.leaf < b.leaf);
  }
};

class TiledCloud {
 public:
  explicit TiledCloud(std::vector<SortedTile> tiles) : tiles_(std::move(tiles)) {}
  size_t size() const { return tiles_.size(); }
  const SortedTile& operator[](size_t t) const { return tiles_[t]; }

  // The leaf with key `key`. REQUIRES: it is one.
  LeafPlace Find(NodeKey key) const {
    const uint64_t code = key.MortonBegin();
    const auto tile =
        std::upper_bound(tiles_.begin(), tiles_.end(), code,
                         [](uint64_t c, const SortedTile& t) { return c < t.key.MortonBegin(); }) -
        1;
    const auto leaves = tile->tree.leaves();
    const auto leaf =
        std::lower_bound(leaves.begin(), leaves.end(), code,
                         [](const Leaf& l, uint64_t c) { return l.key.MortonBegin() < c; });
    assert(leaf != leaves.end() && leaf->key == key);
    return {static_cast<uint32_t>(tile - tiles_.begin()),
            static_cast<uint32_t>(leaf - leaves.begin())};
  }
  std::span<const Vec3f> PointsOf(LeafPlace place) const {
    const SortedTile& tile = tiles_[place.tile];
    const Leaf& leaf = tile.tree.leaves()[place.leaf];
    return tile.points.positions().subspan(leaf.begin, leaf.count);
  }

 private:
  std::vector<SortedTile> tiles_;
};

// A tile with the leaves of the other tiles that touch it: what its analysis reads.
struct TileWithHalo {
  PointBatch points;
  Octree tree;
  uint32_t own_begin = 0;
  uint32_t own_end = 0;
};

// The tiles other than `t` whose cubes meet t's: those holding or inside the 26 cells around it
// at its level.
std::vector<uint32_t> TilesAround(const TiledCloud& cloud, size_t t) {
  const NodeKey key = cloud[t].key;
  const int level = key.level();
  const Cell cell = key.cell();
  const int64_t cells = int64_t{1} << level;
  std::vector<uint32_t> around;
  auto first_at_or_after = [&](uint64_t code) {
    size_t lo = 0, hi = cloud.size();
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (cloud[mid].key.MortonBegin() < code) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const int64_t x = int64_t{cell.x} + dx, y = int64_t{cell.y} + dy, z = int64_t{cell.z} + dz;
        if ((dx | dy | dz) == 0 || x < 0 || y < 0 || z < 0 || x >= cells || y >= cells ||
            z >= cells) {
          continue;
        }
        const NodeKey next = NodeKey::FromCell(
            level,
            Cell{static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)});
        size_t u = first_at_or_after(next.MortonBegin());
        if (u < cloud.size() && cloud[u].key.MortonBegin() == next.MortonBegin() &&
            cloud[u].key.Contains(next)) {
          around.push_back(static_cast<uint32_t>(u));  // a tile at next's level or coarser
          continue;
        }
        if (u > 0 && cloud[u - 1].key.Contains(next)) {
          around.push_back(static_cast<uint32_t>(u - 1));
          continue;
        }
        for (; u < cloud.size() && cloud[u].key.MortonBegin() < next.MortonEnd(); ++u) {
          if (Touches(key, cloud[u].key)) around.push_back(static_cast<uint32_t>(u));
        }
      }
    }
  }
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  return around;
}

TileWithHalo GatherHalo(const TiledCloud& cloud, size_t t) {
  const SortedTile& own = cloud[t];
  std::vector<std::pair<LeafPlace, Leaf>> halo;
  for (const uint32_t u : TilesAround(cloud, t)) {
    const auto leaves = cloud[u].tree.leaves();
    for (uint32_t i = 0; i < leaves.size(); ++i) {
      if (Touches(leaves[i].key, own.key)) halo.push_back({{u, i}, leaves[i]});
    }
  }
  std::sort(halo.begin(), halo.end(), [](const auto& a, const auto& b) {
    return a.second.key.MortonBegin() < b.second.key.MortonBegin();
  });
  const auto own_leaves = own.tree.leaves();
  const uint64_t own_code = own.key.MortonBegin();
  const size_t before =
      std::partition_point(halo.begin(), halo.end(),
                           [&](const auto& h) { return h.second.key.MortonBegin() < own_code; }) -
      halo.begin();
  TileWithHalo out;
  size_t total = own.points.size();
  for (const auto& h : halo) total += h.second.count;
  out.points.Resize(total);
  std::vector<Leaf> leaves;
  leaves.reserve(own_leaves.size() + halo.size());
  uint32_t at = 0;
  auto add = [&](std::span<const Vec3f> points, const Leaf& leaf) {
    std::copy(points.begin(), points.end(), out.points.positions().begin() + at);
    leaves.push_back({leaf.key, at, leaf.count});
    at += leaf.count;
  };
  for (size_t h = 0; h < before; ++h) add(cloud.PointsOf(halo[h].first), halo[h].second);
  out.own_begin = static_cast<uint32_t>(leaves.size());
  for (const Leaf& leaf : own_leaves) {
    add(own.points.positions().subspan(leaf.begin, leaf.count), leaf);
  }
  out.own_end = static_cast<uint32_t>(leaves.size());
  for (size_t h = before; h < halo.size(); ++h) add(cloud.PointsOf(halo[h].first), halo[h].second);
  out.tree = Octree::FromLeaves(own.tree.root(), std::move(leaves));
  return out;
}

TileAnalysis AnalyzeTileOf(const TiledCloud& cloud, size_t t, const SimplifyOptions& options) {
  const SortedTile& own = cloud[t];
  if (cloud.size() == 1) {
    return AnalyzeTile(
        TileView{own.points, own.tree, 0, static_cast<uint32_t>(own.tree.leaves().size()), own.key},
        options);
  }
  const TileWithHalo halo = GatherHalo(cloud, t);
  return AnalyzeTile(TileView{halo.points, halo.tree, halo.own_begin, halo.own_end, own.key},
                     options);
}

// Orientation's second level over every tile's parts: the sign of each leaf, per tile.
std::vector<std::vector<int8_t>> OrientAcrossTiles(const TiledCloud& cloud,
                                                   const std::vector<TileAnalysis>& analyses) {
  std::vector<uint32_t> first_part(analyses.size() + 1, 0);
  for (size_t t = 0; t < analyses.size(); ++t) {
    first_part[t + 1] = first_part[t] + static_cast<uint32_t>(analyses[t].part_top_z.size());
  }
  std::vector<float> top_z;
  top_z.reserve(first_part.back());
  std::vector<PartLink> links;
  for (size_t t = 0; t < analyses.size(); ++t) {
    const TileAnalysis& a = analyses[t];
    top_z.insert(top_z.end(), a.part_top_z.begin(), a.part_top_z.end());
    for (const simplify_internal::TileLink& l : a.links) {
      if (!l.pending) {
        links.push_back({l.scored.a + first_part[t], l.scored.b + first_part[t], l.scored.bucket,
                         l.scored.relation});
        continue;
      }
      const LeafPlace b = cloud.Find(l.b);
      const auto& boundary = analyses[b.tile].boundary;
      const auto frame = std::lower_bound(boundary.begin(), boundary.end(), l.b,
                                          [](const simplify_internal::BoundaryFrame& f, NodeKey k) {
                                            return f.key.MortonBegin() < k.MortonBegin();
                                          });
      assert(frame != boundary.end() && frame->key == l.b);
      links.push_back(
          ScoreLink(l.scored.a + first_part[t], l.a, frame->part + first_part[b.tile], frame->end));
    }
  }
  const std::vector<int8_t> flip = OrientParts(top_z, links);
  std::vector<std::vector<int8_t>> signs(analyses.size());
  for (size_t t = 0; t < analyses.size(); ++t) {
    const TileAnalysis& a = analyses[t];
    signs[t].resize(a.sign.size());
    for (size_t i = 0; i < a.sign.size(); ++i) {
      signs[t][i] = static_cast<int8_t>(a.sign[i] * flip[first_part[t] + a.part[i]]);
    }
  }
  return signs;
}

// The special leaves merged into each leaf of one tile, as compressed rows in leaf order; members
// in the global leaf order.
struct MergeLists {
  std::vector<uint32_t> offsets;
  std::vector<LeafPlace> members;
  std::span<const LeafPlace> Of(size_t leaf) const {
    return {members.data() + offsets[leaf], members.data() + offsets[leaf + 1]};
  }
};

std::vector<MergeLists> BuildMergeLists(const TiledCloud& cloud,
                                        const std::vector<TileAnalysis>& analyses) {
  std::vector<std::vector<std::pair<uint32_t, LeafPlace>>> incoming(analyses.size());
  for (size_t t = 0; t < analyses.size(); ++t) {
    const auto& summaries = analyses[t].summaries;
    for (uint32_t i = 0; i < summaries.size(); ++i) {
      const uint32_t target = summaries[i].merged_into;
      if (target != kNone && target != kElsewhere) {
        incoming[t].push_back({target, {uint32_t(t), i}});
      }
    }
    for (const simplify_internal::OutgoingMerge& m : analyses[t].merges_out) {
      const LeafPlace target = cloud.Find(m.target);
      incoming[target.tile].push_back({target.leaf, {uint32_t(t), m.source}});
    }
  }
  std::vector<MergeLists> lists(analyses.size());
  for (size_t t = 0; t < analyses.size(); ++t) {
    auto& in = incoming[t];
    std::sort(in.begin(), in.end(), [](const auto& a, const auto& b) {
      return a.first < b.first || (a.first == b.first && a.second < b.second);
    });
    const size_t n = analyses[t].summaries.size();
    MergeLists& list = lists[t];
    list.offsets.assign(n + 1, 0);
    for (const auto& [target, source] : in) ++list.offsets[target + 1];
    for (size_t i = 0; i < n; ++i) list.offsets[i + 1] += list.offsets[i];
    for (const auto& [target, source] : in) list.members.push_back(source);
  }
  return lists;
}

void AppendBudgets(const TiledCloud& cloud, size_t t, const TileAnalysis& analysis,
                   const MergeLists& merges, const KeepCounts& keep,
                   std::vector<LeafBudget>& budgets) {
  const auto leaves = cloud[t].tree.leaves();
  for (size_t i = 0; i < leaves.size(); ++i) {
    const LeafSummary& s = analysis.summaries[i];
    if (s.merged_into != kNone) {
      budgets.push_back(LeafBudget{0, 0, 1});
      continue;
    }
    uint32_t available = leaves[i].count;
    for (const LeafPlace& m : merges.Of(i)) {
      available += static_cast<uint32_t>(cloud.PointsOf(m).size());
    }
    switch (s.acts_as) {
      case LeafClass::kCrease:
        budgets.push_back({keep.crease_minimum, available, keep.feature_weight});
        break;
      case LeafClass::kCorner:
        budgets.push_back({keep.corner_minimum, available, keep.feature_weight});
        break;
      default:
        budgets.push_back({0, available, static_cast<float>(s.flat_weight)});
    }
  }
}

// The flat grid's density for each leaf of a tile: its budget weight when on the grid, else 0.
std::vector<uint8_t> FlatGridDensity(const TileAnalysis& analysis) {
  std::vector<uint8_t> density(analysis.summaries.size(), 0);
  for (size_t i = 0; i < density.size(); ++i) {
    const LeafSummary& s = analysis.summaries[i];
    if (OnFlatGrid(s)) density[i] = s.flat_weight;
  }
  return density;
}

// Where each leaf's points start in the sorted grid selection; entry n is its size.
std::vector<uint32_t> GridRanges(std::span<const Leaf> leaves, std::span<const uint32_t> chosen) {
  std::vector<uint32_t> begin(leaves.size() + 1);
  size_t at = 0;
  for (size_t i = 0; i < leaves.size(); ++i) {
    begin[i] = static_cast<uint32_t>(at);
    while (at < chosen.size() && chosen[at] < leaves[i].begin + leaves[i].count) ++at;
  }
  begin[leaves.size()] = static_cast<uint32_t>(at);
  return begin;
}

// What the selection of one tile reads.
struct SelectionInputs {
  const TiledCloud& cloud;
  size_t tile;
  const TileAnalysis& analysis;
  const MergeLists& merges;
  std::span<const int8_t> signs;
  std::span<const uint32_t> budget_keep;  // the tile's leaves' share of the budget
  std::span<const uint8_t> density;
};

PointBatch SelectTilePoints(const SelectionInputs& in, const FlatGridPlan& grid_plan) {
  const SortedTile& tile = in.cloud[in.tile];
  const auto leaves = tile.tree.leaves();
  const std::vector<uint32_t> chosen = grid_plan.SelectIn(
      GridTile{tile.points.positions(), leaves, in.density, tile.key, tile.first_point});
  const std::vector<uint32_t> grid_begin = GridRanges(leaves, chosen);
  std::vector<uint64_t> offsets(leaves.size() + 1, 0);
  for (size_t i = 0; i < leaves.size(); ++i) {
    const uint32_t keep = in.density[i] ? grid_begin[i + 1] - grid_begin[i] : in.budget_keep[i];
    offsets[i + 1] = offsets[i] + keep;
  }
  const auto positions = tile.points.positions();
  PointBatch out(Attributes{.normals = true, .features = true});
  out.Resize(offsets.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const auto& range) {
    PointBatch picked(Attributes{.normals = true, .features = true});
    std::vector<Vec3f> gathered;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const uint32_t keep = static_cast<uint32_t>(offsets[i + 1] - offsets[i]);
      if (keep == 0) continue;
      const LeafSummary& s = in.analysis.summaries[i];
      if (in.density[i]) {
        const Vec3f normal = in.analysis.normals[i] * in.signs[i];
        for (uint32_t k = 0; k < keep; ++k) {
          const size_t at = offsets[i] + k;
          out.positions()[at] = positions[chosen[grid_begin[i] + k]];
          out.normals()[at] = normal;
          out.features()[at] = Feature::kFlat;
        }
        continue;
      }
      assert(s.geometry != kNone);
      std::span<const Vec3f> points = positions.subspan(leaves[i].begin, leaves[i].count);
      if (!in.merges.Of(i).empty()) {
        gathered.assign(points.begin(), points.end());
        for (const LeafPlace& m : in.merges.Of(i)) {
          const auto extra = in.cloud.PointsOf(m);
          gathered.insert(gathered.end(), extra.begin(), extra.end());
        }
        points = gathered;
      }
      picked.Clear();
      SelectLeafPoints(points, in.analysis.geometries[s.geometry], keep, in.signs[i], picked);
      for (size_t k = 0; k < picked.size(); ++k) {
        const size_t at = offsets[i] + k;
        out.positions()[at] = picked.positions()[k];
        out.normals()[at] = picked.normals()[k].normalized();
        out.features()[at] = picked.features()[k];
      }
    }
  });
  return out;
}

uint64_t RequestedPoints(const SimplifyOptions& options, uint64_t input, SimplifyStats& stats) {
  const uint64_t wanted = options.target_points
                              ? *options.target_points
                              : static_cast<uint64_t>(std::llround(options.rate * input));
  if (wanted > input) {
    stats.target_reached = false;
    stats.shortfall = "asked for " + std::to_string(wanted) + " points but the cloud has only " +
                      std::to_string(input);
    return input;
  }
  if (wanted == 0) {
    stats.target_reached = false;
    stats.shortfall = "the request rounds to 0 points; keeping 1";
    return 1;
  }
  return wanted;
}

void CountLeafStats(const TileAnalysis& analysis, SimplifyStats& stats) {
  stats.leaves += analysis.summaries.size();
  for (const LeafSummary& s : analysis.summaries) {
    ++stats.leaves_by_class[static_cast<int>(s.leaf_class)];
    ++stats.leaves_by_rule[static_cast<int>(s.rule)];
    if (s.leaf_class == LeafClass::kSpecial) ++stats.special_acting_as[static_cast<int>(s.acts_as)];
    if (s.merged_into != kNone) ++stats.special_merged;
  }
}

// FAILED_PRECONDITION unless every tile's parent holds more than `least` points (the tiles inside
// a node are consecutive in Morton order).
Status CheckTiles(const SimplifyTiles& tiles, uint64_t least) {
  const size_t n = tiles.tiles();
  if (n == 1 && tiles.key(0) == NodeKey()) return Status::Ok();
  std::vector<uint64_t> prefix(n + 1, 0);
  for (size_t t = 0; t < n; ++t) prefix[t + 1] = prefix[t] + tiles.points(t);
  for (size_t t = 0; t < n; ++t) {
    const NodeKey key = tiles.key(t);
    if (t > 0 && !(tiles.key(t - 1).MortonEnd() <= key.MortonBegin())) {
      return FailedPreconditionError("tiles must be disjoint nodes in Morton order");
    }
    if (key == NodeKey()) return FailedPreconditionError("the root tile must be the only one");
    const NodeKey parent = key.Parent();
    size_t begin = t, end = t + 1;
    while (begin > 0 && parent.Contains(tiles.key(begin - 1))) --begin;
    while (end < n && parent.Contains(tiles.key(end))) ++end;
    if (prefix[end] - prefix[begin] <= least) {
      return FailedPreconditionError("tile " + std::to_string(t) + "'s parent node holds " +
                                     std::to_string(prefix[end] - prefix[begin]) +
                                     " points, not more than " + std::to_string(least) +
                                     ": plan tiles with a budget of at least " +
                                     std::to_string(least));
    }
  }
  return Status::Ok();
}

// Runs body(t) for every tile in parallel; the first error in tile order.
template <typename Body>
Status ForEachTile(size_t tiles, Body body) {
  std::vector<Status> statuses(tiles);
  tbb::parallel_for(size_t{0}, tiles, [&](size_t t) { statuses[t] = body(t); });
  for (Status& s : statuses) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

// The whole cloud as the one tile.
class WholeCloud final : public SimplifyTiles {
 public:
  explicit WholeCloud(PointBatch cloud, double margin)
      : root_(Cube::Around(BoundingBox(cloud.positions()), margin)),
        points_(cloud.size()),
        cloud_(std::move(cloud)) {}
  const Cube& root() const override { return root_; }
  size_t tiles() const override { return 1; }
  NodeKey key(size_t) const override { return NodeKey(); }
  uint64_t points(size_t) const override { return points_; }
  Result<PointBatch> Read(size_t) override { return std::move(cloud_); }

 private:
  Cube root_;
  uint64_t points_ = 0;
  PointBatch cloud_;
};

}  // namespace

Status ValidateSimplifyOptions(const SimplifyOptions& options) {
  if (!options.target_points && !(options.rate > 0 && options.rate <= 1)) {
    return InvalidArgumentError("rate " + std::to_string(options.rate) +
                                " is outside (0, 1]: it is output points / input points");
  }
  if (options.target_points && *options.target_points == 0) {
    return InvalidArgumentError("target points must be at least 1");
  }
  PCM_RETURN_IF_ERROR(ValidateOctreeOptions(options.octree));
  return ValidateClassifyOptions(options.classify);
}

LeafClasses ClassifyLeaves(const PointBatch& cloud, const Octree& octree,
                           const SimplifyOptions& options) {
  const TileAnalysis analysis = AnalyzeTile(
      TileView{cloud, octree, 0, static_cast<uint32_t>(octree.leaves().size()), NodeKey()},
      options);
  LeafClasses classes;
  for (const LeafSummary& s : analysis.summaries) {
    classes.own.push_back(s.leaf_class);
    classes.acts_as.push_back(s.acts_as);
  }
  return classes;
}

Result<SimplifyStats> SimplifyTiled(SimplifyTiles& tiles, const SimplifyOptions& options,
                                    const SimplifiedTile& output, const JobContext& context) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  const size_t n = tiles.tiles();
  uint64_t input = 0;
  for (size_t t = 0; t < n; ++t) input += tiles.points(t);
  if (input == 0) return InvalidArgumentError("the cloud has no points");
  PCM_RETURN_IF_ERROR(CheckTiles(
      tiles, std::max<uint64_t>(kOrientationBlockPoints, uint64_t(options.octree.leaf_capacity))));
  SimplifyStats stats;
  stats.input_points = input;
  stats.requested_rate = options.target_points
                             ? static_cast<double>(*options.target_points) / double(input)
                             : options.rate;
  stats.requested_points = RequestedPoints(options, input, stats);

  // Pass 1: each tile's subtree, its points in leaf order.
  auto start = Clock::now();
  context.Report(Phase::kBuild, 0, input);
  std::vector<SortedTile> sorted(n);
  PCM_RETURN_IF_ERROR(ForEachTile(n, [&](size_t t) -> Status {
    PCM_ASSIGN_OR_RETURN(PointBatch points, tiles.Read(t));
    if (points.size() != tiles.points(t)) {
      return DataLossError("tile " + std::to_string(t) + " read " + std::to_string(points.size()) +
                           " points of " + std::to_string(tiles.points(t)));
    }
    if (points.size() >= std::numeric_limits<uint32_t>::max()) {
      return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
    }
    sorted[t].key = tiles.key(t);
    sorted[t].tree = Octree::BuildSubtree(points, tiles.root(), sorted[t].key, options.octree);
    sorted[t].points = std::move(points);
    return Status::Ok();
  }));
  for (size_t t = 1; t < n; ++t) {
    sorted[t].first_point = sorted[t - 1].first_point + sorted[t - 1].points.size();
  }
  const TiledCloud cloud(std::move(sorted));
  stats.seconds_build = SecondsSince(start);
  if (context.IsCancelled()) return CancelledError("simplify cancelled while building the octree");

  // Pass 2: classes, special leaves and orientation's first level, tile by tile.
  start = Clock::now();
  context.Report(Phase::kAnalyze, 0, n);
  std::vector<TileAnalysis> analyses(n);
  PCM_RETURN_IF_ERROR(ForEachTile(n, [&](size_t t) -> Status {
    if (context.IsCancelled()) return CancelledError("simplify cancelled while analysing leaves");
    analyses[t] = AnalyzeTileOf(cloud, t, options);
    return Status::Ok();
  }));
  const std::vector<std::vector<int8_t>> signs = OrientAcrossTiles(cloud, analyses);
  stats.seconds_analyze = SecondsSince(start);

  // The budget over all leaves; then the flat grid over all tiles.
  start = Clock::now();
  context.Report(Phase::kSelect, 0, stats.requested_points);
  const std::vector<MergeLists> merges = BuildMergeLists(cloud, analyses);
  std::vector<LeafBudget> budgets;
  std::vector<size_t> first_leaf(n + 1, 0);
  for (size_t t = 0; t < n; ++t) {
    AppendBudgets(cloud, t, analyses[t], merges[t], options.keep, budgets);
    first_leaf[t + 1] = budgets.size();
  }
  const std::vector<uint32_t> keep = AllocateBudget(budgets, stats.requested_points);
  std::vector<LeafBudget>().swap(budgets);
  std::vector<std::vector<uint8_t>> density(n);
  uint64_t flat_budget = 0;  // flat leaves' points are taken together on a grid
  for (size_t t = 0; t < n; ++t) {
    density[t] = FlatGridDensity(analyses[t]);
    for (size_t i = 0; i < density[t].size(); ++i) {
      if (density[t][i]) flat_budget += keep[first_leaf[t] + i];
    }
  }
  auto for_each_grid_tile = [&](const std::function<Status(const GridTile&)>& visit) -> Status {
    for (size_t t = 0; t < n; ++t) {
      PCM_RETURN_IF_ERROR(visit(GridTile{cloud[t].points.positions(), cloud[t].tree.leaves(),
                                         density[t], cloud[t].key, cloud[t].first_point}));
    }
    return Status::Ok();
  };
  PCM_ASSIGN_OR_RETURN(const FlatGridPlan grid,
                       FlatGridPlan::Make(tiles.root(), n, flat_budget, for_each_grid_tile));

  // Pass 3: each tile's points, in tile order.
  std::vector<PointBatch> outputs(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t t) {
    const SelectionInputs in{
        cloud,       t,
        analyses[t], merges[t],
        signs[t],    std::span(keep).subspan(first_leaf[t], first_leaf[t + 1] - first_leaf[t]),
        density[t]};
    outputs[t] = SelectTilePoints(in, grid);
  });
  stats.seconds_select = SecondsSince(start);
  for (size_t t = 0; t < n; ++t) {
    CountLeafStats(analyses[t], stats);
    stats.output_points += outputs[t].size();
    for (Feature f : outputs[t].features()) ++stats.points_by_feature[static_cast<int>(f)];
    PCM_RETURN_IF_ERROR(output(t, std::move(outputs[t])));
  }
  stats.achieved_rate = static_cast<double>(stats.output_points) / double(stats.input_points);
  return stats;
}

Result<SimplifyResult> Simplify(PointBatch cloud, const SimplifyOptions& options,
                                const JobContext& context) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  if (cloud.empty()) return InvalidArgumentError("the cloud has no points");
  if (cloud.size() >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
  }
  WholeCloud whole(std::move(cloud), options.octree.margin);
  SimplifyResult result;
  PCM_ASSIGN_OR_RETURN(result.stats, SimplifyTiled(
                                         whole, options,
                                         [&](size_t, PointBatch&& points) {
                                           result.points = std::move(points);
                                           return Status::Ok();
                                         },
                                         context));
  return result;
}

}  // namespace pcm
