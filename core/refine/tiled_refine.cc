#include "core/refine/tiled_refine.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/refine/refine_round.h"
#include "core/refine/round_tiles.h"
#include "core/tiles/tile_flow.h"
#include "core/tiles/tile_passes.h"

namespace pcm {
namespace {

using refine_internal::kTagged;
using refine_internal::RoundFans;
using refine_internal::RoundLeaves;
using refine_internal::RoundStore;
using refine_internal::RoundView;
using refine_internal::SpokeCut;
using refine_internal::TileNeighbourhood;

std::string TileName(size_t t) { return "tile " + std::to_string(t); }

// Tile t's view: its neighbourhood, or for a single tile in memory the tile and tree themselves.
struct TileWork {
  std::optional<TileNeighbourhood> gathered;
  const PointBatch* whole = nullptr;
  const Octree* whole_tree = nullptr;

  RoundView View() const {
    if (gathered) {
      const PointBatch& p = gathered->points;
      return RoundView{p.positions(),       p.normals(),       p.features(),        *gathered->tree,
                       gathered->own_begin, gathered->own_end, gathered->fan_leaves};
    }
    return RoundView{whole->positions(),
                     whole->normals(),
                     whole->features(),
                     *whole_tree,
                     0,
                     static_cast<uint32_t>(whole_tree->leaves().size())};
  }
};

Result<TileWork> WorkFor(size_t t, const RoundLeaves& leaves, const RoundStore& store) {
  TileWork work;
  if (leaves.tiles() == 1 && store.InMemory(0) != nullptr) {
    work.whole = store.InMemory(0);
    work.whole_tree = &leaves.tree();
    return work;
  }
  PCM_ASSIGN_OR_RETURN(work.gathered, leaves.Gather(t, store));
  return work;
}

// The points of one tile as a round needs them: tagged, with unit normals.
Result<PointBatch> ReadTile(CloudTiles& tiles, size_t t) {
  PCM_ASSIGN_OR_RETURN(PointBatch points, tiles.Read(t));
  if (points.size() != tiles.points(t)) {
    return DataLossError(TileName(t) + " read " + std::to_string(points.size()) + " points of " +
                         std::to_string(tiles.points(t)));
  }
  PCM_RETURN_IF_ERROR(refine_internal::PrepareCloud(points));
  return points;
}

// The cut keeping the `needed` longest of all tiles' spokes, as LongestSpokesCut over their
// concatenation in tile order gives it, split into each tile's share of the ties. Reads each
// tile's lengths three times (a histogram of the lengths' high bits, then of the low bits of
// those in the threshold's bin, then the ties per tile) instead of holding them all.
Result<std::vector<SpokeCut>> CutAcrossTiles(const RoundStore& store,
                                             std::span<const uint64_t> spokes, uint64_t needed) {
  const size_t n = spokes.size();
  auto bits = [](float l) { return std::bit_cast<uint32_t>(l); };  // lengths are >= +0
  std::vector<uint64_t> histogram(size_t{1} << 16);
  auto for_each_length = [&](const auto& visit) -> Status {
    for (size_t t = 0; t < n; ++t) {
      PCM_ASSIGN_OR_RETURN(const std::vector<float> lengths, store.Lengths(t, spokes[t]));
      for (const float l : lengths) visit(t, bits(l));
    }
    return Status::Ok();
  };
  // The bin holding the rank-th largest, and how many lie in higher bins.
  auto find = [&](uint64_t rank, uint64_t& above) {
    uint32_t bin = 0xffff;
    above = 0;
    while (above + histogram[bin] < rank) above += histogram[bin--];
    return bin;
  };
  PCM_RETURN_IF_ERROR(for_each_length([&](size_t, uint32_t b) { ++histogram[b >> 16]; }));
  uint64_t above_high = 0;
  const uint32_t high = find(needed, above_high);
  std::fill(histogram.begin(), histogram.end(), 0);
  PCM_RETURN_IF_ERROR(for_each_length([&](size_t, uint32_t b) {
    if ((b >> 16) == high) ++histogram[b & 0xffff];
  }));
  uint64_t above_low = 0;
  const uint32_t low = find(needed - above_high, above_low);
  const uint32_t threshold = high << 16 | low;
  std::vector<uint64_t> equal(n, 0);
  PCM_RETURN_IF_ERROR(for_each_length([&](size_t t, uint32_t b) { equal[t] += b == threshold; }));
  uint64_t ties = needed - above_high - above_low;
  std::vector<SpokeCut> cuts(n);
  for (size_t t = 0; t < n; ++t) {
    cuts[t].threshold = std::bit_cast<float>(threshold);
    cuts[t].ties = std::min(ties, equal[t]);
    ties -= cuts[t].ties;
  }
  return cuts;
}

}  // namespace

Result<TiledRound> RefineRoundTiled(CloudTiles& tiles, uint64_t needed,
                                    const RefineOptions& options, const RoundTileOutput& output,
                                    const JobContext& context, const TiledRoundOptions& run) {
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(options));
  if (run.max_in_flight == 0) return InvalidArgumentError("max tiles in flight must be at least 1");
  if (needed == 0) return InvalidArgumentError("a round must be asked for at least one point");
  const size_t n = tiles.tiles();
  const Cube root = tiles.root();
  std::vector<uint64_t> first_point(n + 1, 0);
  for (size_t t = 0; t < n; ++t) first_point[t + 1] = first_point[t] + tiles.points(t);
  const uint64_t points = first_point[n];
  if (points == 0) return InvalidArgumentError("the cloud has no points");
  if (points >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError("a refinement round holds at most 2^32 - 1 points");
  }
  RoundStore store(run.scratch, n);
  TiledRound result;
  result.round.points_before = points;

  // Pass 1: each tile's subtree, its points in leaf order.
  std::vector<std::vector<Leaf>> tile_leaves(n);
  PCM_RETURN_IF_ERROR(
      ForEachTile(n, run.max_in_flight, context, Phase::kBuild, "refine", [&](size_t t) -> Status {
        PCM_ASSIGN_OR_RETURN(PointBatch tile, ReadTile(tiles, t));
        const Octree tree = Octree::BuildSubtree(
            tile, root, tiles.key(t), OctreeOptions{.leaf_capacity = options.leaf_capacity});
        tile_leaves[t].assign(tree.leaves().begin(), tree.leaves().end());
        return store.PutPoints(t, std::move(tile));
      }));
  std::vector<size_t> first_leaf(n + 1, 0);
  for (size_t t = 0; t < n; ++t) first_leaf[t + 1] = first_leaf[t] + tile_leaves[t].size();
  std::vector<Leaf> all;
  all.reserve(first_leaf[n]);
  refine_internal::LeafLevels levels{};
  for (size_t t = 0; t < n; ++t) {
    refine_internal::CountLeafLevels(tile_leaves[t], levels);
    for (Leaf leaf : tile_leaves[t]) {
      leaf.begin += static_cast<uint32_t>(first_point[t]);
      all.push_back(leaf);
    }
    std::vector<Leaf>().swap(tile_leaves[t]);
  }
  result.leaf_side = refine_internal::MedianLeafSide(root, levels);
  const RoundLeaves leaves(Octree::FromLeaves(root, std::move(all)), std::move(first_leaf),
                           first_point);

  // The round has more spokes than it needs only when needed < kMaxFanSize * points (a point
  // has at most kMaxFanSize). Then pass 2 makes every tile's spokes' points and keeps them with
  // the spokes' lengths, the cut across tiles follows, and pass 3 emits the kept ones; otherwise
  // pass 3 makes and emits every spoke's point at once.
  const bool may_cut = needed < kMaxFanSize * points;
  std::vector<uint64_t> spokes(n, 0);
  std::vector<double> moved(n, 0.0);
  if (may_cut) {
    PCM_RETURN_IF_ERROR(ForEachTile(
        n, run.max_in_flight, context, Phase::kAnalyze, "refine", [&](size_t t) -> Status {
          PCM_ASSIGN_OR_RETURN(const TileWork work, WorkFor(t, leaves, store));
          const RoundView view = work.View();
          PCM_ASSIGN_OR_RETURN(const RoundFans fans,
                               refine_internal::BuildRoundFans(view, options.fan, context));
          spokes[t] = fans.spokes();
          RoundStore::Made made;
          made.points.Resize(spokes[t]);
          made.moved.resize(spokes[t]);
          PCM_ASSIGN_OR_RETURN(moved[t],
                               refine_internal::MakeRoundPoints(
                                   view, fans, {}, made.points.positions(), made.points.normals(),
                                   made.points.features(), context, made.moved));
          PCM_RETURN_IF_ERROR(store.PutLengths(t, refine_internal::SpokeLengths(view, fans)));
          return store.PutMade(t, std::move(made));
        }));
  }
  uint64_t total = 0;
  for (const uint64_t s : spokes) total += s;
  std::optional<std::vector<SpokeCut>> cuts;
  if (may_cut && total > needed) {
    PCM_ASSIGN_OR_RETURN(cuts, CutAcrossTiles(store, spokes, needed));
  }

  // Pass 3: each tile's points and new points, emitted in tile order.
  auto make = [&](size_t t) -> Result<PointBatch> {
    PCM_ASSIGN_OR_RETURN(const TileWork work, WorkFor(t, leaves, store));
    const RoundView view = work.View();
    PCM_ASSIGN_OR_RETURN(const RoundFans fans,
                         refine_internal::BuildRoundFans(view, options.fan, context));
    spokes[t] = fans.spokes();
    const uint32_t first = view.FirstOwnPoint(), end = view.EndOwnPoint();
    const size_t own = end - first;
    PointBatch out(kTagged);
    out.Resize(own + spokes[t]);
    std::copy(view.positions.begin() + first, view.positions.begin() + end,
              out.positions().begin());
    std::copy(view.normals.begin() + first, view.normals.begin() + end, out.normals().begin());
    std::copy(view.features.begin() + first, view.features.begin() + end, out.features().begin());
    PCM_ASSIGN_OR_RETURN(
        moved[t], refine_internal::MakeRoundPoints(view, fans, {}, out.positions().subspan(own),
                                                   out.normals().subspan(own),
                                                   out.features().subspan(own), context));
    return out;
  };
  auto take = [&](size_t t) -> Result<PointBatch> {
    PointBatch out(kTagged);
    out.Reserve(tiles.points(t));
    PCM_RETURN_IF_ERROR(store.AppendPoints(t, 0, tiles.points(t), out));
    PCM_ASSIGN_OR_RETURN(const RoundStore::Made made, store.TakeMade(t, spokes[t]));
    std::vector<uint8_t> keep;
    if (cuts) {
      PCM_ASSIGN_OR_RETURN(const std::vector<float> lengths, store.Lengths(t, spokes[t]));
      keep = refine_internal::KeptSpokes(lengths, (*cuts)[t]);
      moved[t] = 0;
    }
    for (size_t e = 0; e < made.points.size(); ++e) {
      if (!keep.empty() && !keep[e]) continue;
      out.AppendFrom(made.points, e);
      if (!keep.empty()) moved[t] += made.moved[e];
    }
    return out;
  };
  TileFlowOptions flow;
  flow.tiles = n;
  flow.max_in_flight = run.max_in_flight;
  PCM_RETURN_IF_ERROR(RunTileFlow(
      flow, [&](size_t t) -> Result<PointBatch> { return may_cut ? take(t) : make(t); },
      [&](size_t t, PointBatch&& both) -> Status {
        const size_t own = tiles.points(t);
        result.box.Extend(BoundingBox(both.positions()));
        for (const Feature f : both.features().subspan(own)) {
          ++result.added_by_feature[static_cast<int>(f)];
        }
        result.round.added += both.size() - own;
        return output(t, both, own);
      },
      context));
  for (size_t t = 0; t < n; ++t) {
    result.round.candidates += spokes[t];
    result.moved_sum += moved[t];
  }
  return result;
}

}  // namespace pcm
