#include "core/simplify/simplify.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/simplify/budget.h"
#include "core/simplify/flat_grid.h"
#include "core/simplify/orientation.h"
#include "core/simplify/tile_analysis.h"
#include "core/simplify/tile_budget.h"
#include "core/simplify/tile_halo.h"
#include "core/simplify/tile_keeper.h"
#include "core/tiles/tile_flow.h"
#include "core/tiles/tile_passes.h"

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

using simplify_internal::BudgetsOf;
using simplify_internal::GatherHalo;
using simplify_internal::LeafIndexOf;
using simplify_internal::LeafPlace;
using simplify_internal::LeafResults;
using simplify_internal::LeavesOnFaces;
using simplify_internal::RoundAcrossTiles;
using simplify_internal::SortedTile;
using simplify_internal::TileIndex;
using simplify_internal::TileKeep;
using simplify_internal::TileKeeper;
using simplify_internal::TileRounding;
using simplify_internal::TileWithHalo;

// What the global steps need of each tile's analysis; the rest waits in the keeper.
struct TileGlobals {
  std::vector<float> part_top_z;
  std::vector<PartLink> links;
  std::vector<simplify_internal::PendingLink> pending;
  std::vector<simplify_internal::BoundaryFrame> boundary;
  std::vector<simplify_internal::OutgoingMerge> merges_out;
  BudgetTally budgets;           // of the tile's leaves, with the tile's own merges
  std::vector<uint8_t> density;  // the flat grid's, per leaf: the budget weight, or 0
  GridExtent grid_extent;        // of the leaves with a density
};

TileGlobals GlobalsOf(TileAnalysis& analysis, const SortedTile& sorted,
                      std::span<const LeafBudget> budgets) {
  TileGlobals g;
  const auto& summaries = analysis.leaves.summaries;
  const auto leaves = sorted.leaves();
  g.budgets.Add(budgets);
  g.density.assign(summaries.size(), 0);
  for (size_t i = 0; i < summaries.size(); ++i) {
    if (OnFlatGrid(summaries[i])) g.density[i] = summaries[i].flat_weight;
  }
  g.grid_extent.Add(leaves, g.density);
  g.part_top_z = std::move(analysis.part_top_z);
  g.links = StrongestLinks(analysis.links);
  std::vector<PartLink>().swap(analysis.links);
  g.pending = std::move(analysis.pending);
  g.boundary = std::move(analysis.boundary);
  g.merges_out = std::move(analysis.merges_out);
  return g;
}

// Orientation's second level over every tile's parts: a flip per part, and where each tile's
// parts start.
struct PartFlips {
  std::vector<uint32_t> first_part;  // per tile, and the total
  std::vector<int8_t> flip;
};

PartFlips OrientAcrossTiles(const TileIndex& tiles, const std::vector<TileGlobals>& globals) {
  PartFlips out;
  out.first_part.assign(globals.size() + 1, 0);
  for (size_t t = 0; t < globals.size(); ++t) {
    out.first_part[t + 1] = out.first_part[t] + static_cast<uint32_t>(globals[t].part_top_z.size());
  }
  const auto& first_part = out.first_part;
  std::vector<float> top_z;
  top_z.reserve(first_part.back());
  std::vector<PartLink> links;
  links.reserve(globals.size() == 1 ? globals[0].links.size() : 0);
  for (size_t t = 0; t < globals.size(); ++t) {
    const TileGlobals& g = globals[t];
    top_z.insert(top_z.end(), g.part_top_z.begin(), g.part_top_z.end());
    size_t next_pending = 0;
    for (const PartLink& l : g.links) {
      if (l.bucket != simplify_internal::kPending) {
        links.push_back({l.a + first_part[t], l.b + first_part[t], l.bucket, l.relation});
        continue;
      }
      const simplify_internal::PendingLink& p = g.pending[next_pending++];
      const uint32_t u = tiles.TileOf(p.b);
      const auto& boundary = globals[u].boundary;
      const auto frame = std::partition_point(boundary.begin(), boundary.end(),
                                              [&](const simplify_internal::BoundaryFrame& f) {
                                                return f.key.MortonBegin() < p.b.MortonBegin();
                                              });
      assert(frame != boundary.end() && frame->key == p.b);
      links.push_back(ScoreLink(l.a + first_part[t], p.a, frame->part + first_part[u], frame->end));
    }
  }
  out.flip = OrientParts(top_z, links);
  return out;
}

// A special leaf merged into a leaf of another tile, as the target's tile sees it.
struct IncomingMerge {
  NodeKey target;
  LeafPlace source;
  Leaf source_leaf;  // in the source's tile
};

// Cross-tile merges by target tile; their points counted into the targets' budgets (kept and
// tallied).
Result<std::vector<std::vector<IncomingMerge>>> SendMerges(TileKeeper& keeper,
                                                           const TileIndex& tiles,
                                                           std::vector<TileGlobals>& globals,
                                                           BudgetTally& tally) {
  std::vector<std::vector<IncomingMerge>> incoming(globals.size());
  for (size_t t = 0; t < globals.size(); ++t) {
    for (const simplify_internal::OutgoingMerge& m : globals[t].merges_out) {
      incoming[tiles.TileOf(m.target)].push_back(
          {m.target, {static_cast<uint32_t>(t), m.source}, m.source_leaf});
    }
    std::vector<simplify_internal::OutgoingMerge>().swap(globals[t].merges_out);
  }
  for (size_t t = 0; t < globals.size(); ++t) {
    if (incoming[t].empty()) continue;
    PCM_ASSIGN_OR_RETURN(const auto tree, keeper.Leaves(t));
    PCM_ASSIGN_OR_RETURN(std::vector<LeafBudget> budgets, keeper.Budgets(t));
    for (const IncomingMerge& m : incoming[t]) {
      LeafBudget& target = budgets[LeafIndexOf(tree->leaves(), m.target)];
      tally.Add(target, -1);
      target.available += m.source_leaf.count;
      tally.Add(target);
    }
    PCM_RETURN_IF_ERROR(keeper.PutBudgets(t, std::move(budgets)));
  }
  return incoming;
}

// The special leaves merged into each leaf of one tile, as compressed rows in leaf order with
// their points; members in the global leaf order.
struct MergedPoints {
  std::vector<uint32_t> offsets;
  std::vector<std::vector<Vec3f>> members;  // each member's points
  std::span<const std::vector<Vec3f>> Of(size_t leaf) const {
    return {members.data() + offsets[leaf], members.data() + offsets[leaf + 1]};
  }
};

Result<MergedPoints> GatherMerges(const TileKeeper& keeper, size_t t, const SortedTile& sorted,
                                  const LeafResults& results,
                                  std::span<const IncomingMerge> incoming) {
  struct Member {
    uint32_t target;
    LeafPlace source;
    Leaf leaf;
  };
  std::vector<Member> members;
  for (uint32_t i = 0; i < results.summaries.size(); ++i) {
    const uint32_t target = results.summaries[i].merged_into;
    if (target != kNone && target != kElsewhere) {
      members.push_back({target, {static_cast<uint32_t>(t), i}, sorted.leaves()[i]});
    }
  }
  for (const IncomingMerge& m : incoming) {
    members.push_back({LeafIndexOf(sorted.leaves(), m.target), m.source, m.source_leaf});
  }
  std::sort(members.begin(), members.end(), [](const Member& a, const Member& b) {
    return a.target < b.target || (a.target == b.target && a.source < b.source);
  });
  MergedPoints out;
  out.offsets.assign(results.summaries.size() + 1, 0);
  for (const Member& m : members) ++out.offsets[m.target + 1];
  for (size_t i = 0; i < results.summaries.size(); ++i) out.offsets[i + 1] += out.offsets[i];
  for (const Member& m : members) {
    if (m.source.tile == t) {
      const auto p = sorted.points.positions().subspan(m.leaf.begin, m.leaf.count);
      out.members.emplace_back(p.begin(), p.end());
    } else {
      PCM_ASSIGN_OR_RETURN(std::vector<Vec3f> p,
                           keeper.PointsOf(m.source.tile, std::span(&m.leaf, 1)));
      out.members.push_back(std::move(p));
    }
  }
  return out;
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
  const SortedTile& sorted;
  NodeKey key;
  uint64_t first_point;
  const LeafResults& results;
  const MergedPoints& merges;
  std::span<const int8_t> signs;
  std::span<const uint32_t> budget_keep;  // the tile's leaves' share of the budget
  std::span<const uint8_t> density;
};

PointBatch SelectTilePoints(const SelectionInputs& in, FlatGridPlan& grid_plan) {
  const auto leaves = in.sorted.leaves();
  const auto positions = in.sorted.points.positions();
  const std::vector<uint32_t> chosen =
      grid_plan.SelectIn(GridTile{positions, leaves, in.density, in.key, in.first_point});
  const std::vector<uint32_t> grid_begin = GridRanges(leaves, chosen);
  std::vector<uint64_t> offsets(leaves.size() + 1, 0);
  for (size_t i = 0; i < leaves.size(); ++i) {
    const uint32_t keep = in.density[i] ? grid_begin[i + 1] - grid_begin[i] : in.budget_keep[i];
    offsets[i + 1] = offsets[i] + keep;
  }
  PointBatch out(Attributes{.normals = true, .features = true});
  out.Resize(offsets.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const auto& range) {
    PointBatch picked(Attributes{.normals = true, .features = true});
    std::vector<Vec3f> gathered;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const uint32_t keep = static_cast<uint32_t>(offsets[i + 1] - offsets[i]);
      if (keep == 0) continue;
      const LeafSummary& s = in.results.summaries[i];
      if (in.density[i]) {
        const Vec3f normal = in.results.normals[i] * in.signs[i];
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
        for (const std::vector<Vec3f>& extra : in.merges.Of(i)) {
          gathered.insert(gathered.end(), extra.begin(), extra.end());
        }
        points = gathered;
      }
      picked.Clear();
      SelectLeafPoints(points, in.results.geometries[s.geometry], keep, in.signs[i], picked);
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

void CountLeafStats(std::span<const LeafSummary> summaries, SimplifyStats& stats) {
  stats.leaves += summaries.size();
  for (const LeafSummary& s : summaries) {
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
  const TileAnalysis analysis =
      AnalyzeTile(
          TileView{cloud, octree, 0, static_cast<uint32_t>(octree.leaves().size()), NodeKey()},
          options)
          .value();  // never cancelled: no context
  LeafClasses classes;
  for (const LeafSummary& s : analysis.leaves.summaries) {
    classes.own.push_back(s.leaf_class);
    classes.acts_as.push_back(s.acts_as);
  }
  return classes;
}

Result<SimplifyStats> SimplifyTiled(SimplifyTiles& tiles, const SimplifyOptions& options,
                                    const SimplifiedTile& output, const JobContext& context,
                                    const TiledRunOptions& run) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  if (run.max_in_flight == 0) return InvalidArgumentError("max tiles in flight must be at least 1");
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
  std::vector<NodeKey> keys(n);
  std::vector<uint64_t> first_point(n + 1, 0);
  for (size_t t = 0; t < n; ++t) {
    keys[t] = tiles.key(t);
    first_point[t + 1] = first_point[t] + tiles.points(t);
  }
  const TileIndex index(std::move(keys));
  const Cube root = tiles.root();
  TileKeeper keeper(run.scratch, n, root);
  std::vector<std::vector<Leaf>> on_faces(n);  // per tile, for its neighbours' halos

  // Pass 1: each tile's subtree, its points in leaf order.
  auto start = Clock::now();
  PCM_RETURN_IF_ERROR(ForEachTile(
      n, run.max_in_flight, context, Phase::kBuild, "simplify", [&](size_t t) -> Status {
        PCM_ASSIGN_OR_RETURN(PointBatch points, tiles.Read(t));
        if (points.size() != tiles.points(t)) {
          return DataLossError("tile " + std::to_string(t) + " read " +
                               std::to_string(points.size()) + " points of " +
                               std::to_string(tiles.points(t)));
        }
        if (points.size() >= std::numeric_limits<uint32_t>::max()) {
          return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
        }
        Octree tree = Octree::BuildSubtree(points, root, index[t], options.octree);
        if (n > 1) on_faces[t] = LeavesOnFaces(index[t], tree.leaves());
        return keeper.PutSorted(t, SortedTile{std::move(points), std::move(tree)});
      }));
  stats.seconds_build = SecondsSince(start);

  // Pass 2: classes, special leaves and orientation's first level, tile by tile.
  start = Clock::now();
  std::vector<TileGlobals> globals(n);
  PCM_RETURN_IF_ERROR(ForEachTile(
      n, run.max_in_flight, context, Phase::kAnalyze, "simplify", [&](size_t t) -> Status {
        PCM_ASSIGN_OR_RETURN(const auto sorted, keeper.Sorted(t));
        const auto own_leaves = static_cast<uint32_t>(sorted->leaves().size());
        TileAnalysis analysis;
        if (n == 1) {
          PCM_ASSIGN_OR_RETURN(
              analysis, AnalyzeTile(TileView{sorted->points, sorted->tree, 0, own_leaves, index[t]},
                                    options, context));
        } else {
          PCM_ASSIGN_OR_RETURN(const TileWithHalo halo,
                               GatherHalo(keeper, index, on_faces, t, *sorted, root));
          PCM_ASSIGN_OR_RETURN(
              analysis,
              AnalyzeTile(TileView{halo.points, halo.tree, halo.own_begin, halo.own_end, index[t]},
                          options, context));
        }
        std::vector<LeafBudget> budgets =
            BudgetsOf(analysis.leaves.summaries, sorted->leaves(), options.keep);
        globals[t] = GlobalsOf(analysis, *sorted, budgets);
        PCM_RETURN_IF_ERROR(keeper.PutBudgets(t, std::move(budgets)));
        return keeper.PutResults(t, std::move(analysis.leaves));
      }));
  const PartFlips flips = OrientAcrossTiles(index, globals);
  for (TileGlobals& g : globals) {
    std::vector<PartLink>().swap(g.links);
    std::vector<simplify_internal::PendingLink>().swap(g.pending);
    std::vector<simplify_internal::BoundaryFrame>().swap(g.boundary);
    std::vector<float>().swap(g.part_top_z);
  }
  stats.seconds_analyze = SecondsSince(start);
  if (context.IsCancelled()) return CancelledError("simplify cancelled while analysing leaves");

  // The budget over all leaves; then the flat grid over all tiles.
  start = Clock::now();
  context.Report(Phase::kSelect, 0, stats.requested_points);
  BudgetTally tally;
  GridExtent grid_extent;
  for (TileGlobals& g : globals) {
    tally.Add(g.budgets);
    g.budgets = BudgetTally();
    grid_extent.Add(g.grid_extent);
  }
  PCM_ASSIGN_OR_RETURN(const auto incoming, SendMerges(keeper, index, globals, tally));
  uint64_t flat_budget = 0;  // flat leaves' points are taken together on a grid
  std::vector<std::span<const uint8_t>> density(n);
  for (size_t t = 0; t < n; ++t) density[t] = globals[t].density;
  PCM_ASSIGN_OR_RETURN(const TileRounding rounding,
                       RoundAcrossTiles(keeper, FindBudgetLevel(tally, stats.requested_points),
                                        density, flat_budget));
  // Every pass of the grid's plan reads each tile into a buffer of the thread that visits it.
  tbb::enumerable_thread_specific<TileKeeper::Points> buffers;
  auto for_each_grid_tile = [&](TileOrder order,
                                const std::function<Status(const GridTile&)>& visit) -> Status {
    auto visit_tile = [&](size_t t) -> Status {
      TileKeeper::Points& buffer = buffers.local();
      PCM_RETURN_IF_ERROR(keeper.LoadPoints(t, buffer));
      return visit(GridTile{buffer.Positions(), buffer.Leaves(), globals[t].density, index[t],
                            first_point[t]});
    };
    if (order == TileOrder::kConcurrent) {
      return ForEachTile(n, run.max_in_flight, context, "simplify", visit_tile);
    }
    for (size_t t = 0; t < n; ++t) PCM_RETURN_IF_ERROR(visit_tile(t));
    return Status::Ok();
  };
  PCM_ASSIGN_OR_RETURN(FlatGridPlan grid,
                       FlatGridPlan::Make(root, n, flat_budget, grid_extent, for_each_grid_tile));
  buffers.clear();  // before the tiles of pass 3 take the memory

  // Pass 3: each tile's points, emitted in tile order as soon as they are made.
  TileFlowOptions flow;
  flow.tiles = n;
  flow.max_in_flight = run.max_in_flight;
  const Status selected = RunTileFlow(
      flow,
      [&](size_t t) -> Result<PointBatch> {
        PCM_ASSIGN_OR_RETURN(const auto sorted, keeper.Sorted(t));
        PCM_ASSIGN_OR_RETURN(const auto results, keeper.Results(t));
        PCM_ASSIGN_OR_RETURN(const MergedPoints merged,
                             GatherMerges(keeper, t, *sorted, *results, incoming[t]));
        PCM_ASSIGN_OR_RETURN(const std::vector<uint32_t> keep, TileKeep(keeper, rounding, t));
        std::vector<int8_t> signs(results->sign.size());
        for (size_t i = 0; i < signs.size(); ++i) {
          signs[i] = static_cast<int8_t>(results->sign[i] *
                                         flips.flip[flips.first_part[t] + results->part[i]]);
        }
        const SelectionInputs in{*sorted, index[t], first_point[t], *results,
                                 merged,  signs,    keep,           globals[t].density};
        return SelectTilePoints(in, grid);
      },
      [&](size_t t, PointBatch&& points) -> Status {
        PCM_ASSIGN_OR_RETURN(const auto results, keeper.Results(t));
        CountLeafStats(results->summaries, stats);
        stats.output_points += points.size();
        for (Feature f : points.features()) ++stats.points_by_feature[static_cast<int>(f)];
        return output(t, std::move(points));
      },
      context);
  PCM_RETURN_IF_ERROR(selected);
  stats.seconds_select = SecondsSince(start);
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
