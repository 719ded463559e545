#include "core/refine/tiled_refine.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/refine/refine_round.h"
#include "core/tiles/tile_flow.h"
#include "core/tiles/tile_passes.h"

namespace pcm {
namespace {

using refine_internal::RoundFans;
using refine_internal::RoundView;
using refine_internal::SpokeCut;

constexpr const char* kSortedBlob = "refine-points";
constexpr const char* kLengthsBlob = "refine-spokes";
constexpr const char* kMadeBlob = "refine-made";
// A point between passes: position, normal, feature tag.
constexpr size_t kRecordBytes = 2 * sizeof(Vec3f) + sizeof(Feature);
const Attributes kTagged{.normals = true, .features = true};

std::string TileName(size_t t) { return "tile " + std::to_string(t); }

// Each tile's points in leaf order and its spokes' lengths between passes: in memory, or as
// blobs in the scratch.
class RoundStore {
 public:
  RoundStore(TileScratch* scratch, size_t tiles)
      : scratch_(scratch),
        points_(scratch ? 0 : tiles),
        lengths_(scratch ? 0 : tiles),
        made_(scratch ? 0 : tiles) {}
  RoundStore(const RoundStore&) = delete;
  RoundStore& operator=(const RoundStore&) = delete;
  ~RoundStore() {
    if (scratch_ == nullptr) return;
    for (const size_t t : written_) {
      scratch_->Remove(t, kSortedBlob);
      scratch_->Remove(t, kLengthsBlob);
      scratch_->Remove(t, kMadeBlob);
    }
  }

  Status PutPoints(size_t t, PointBatch&& points) {
    if (scratch_ == nullptr) {
      points_[t] = std::move(points);
      return Status::Ok();
    }
    Written(t);
    return scratch_->Write(t, kSortedBlob, Encode(points));
  }

  // The new points of all of tile t's spokes, and how far projection moved each.
  struct Made {
    PointBatch points{kTagged};
    std::vector<float> moved;
  };
  Status PutMade(size_t t, Made&& made) {
    if (scratch_ == nullptr) {
      made_[t] = std::move(made);
      return Status::Ok();
    }
    std::vector<uint8_t> bytes = Encode(made.points);
    const auto* moved = reinterpret_cast<const uint8_t*>(made.moved.data());
    bytes.insert(bytes.end(), moved, moved + made.moved.size() * sizeof(float));
    Written(t);
    return scratch_->Write(t, kMadeBlob, bytes);
  }
  Result<Made> TakeMade(size_t t, uint64_t spokes) {
    if (scratch_ == nullptr) return std::move(made_[t]);
    Made made;
    PCM_RETURN_IF_ERROR(AppendRecords(t, kMadeBlob, 0, spokes, made.points));
    made.moved.resize(spokes);
    PCM_RETURN_IF_ERROR(scratch_->ReadInto(
        t, kMadeBlob, spokes * kRecordBytes,
        {reinterpret_cast<uint8_t*>(made.moved.data()), spokes * sizeof(float)}));
    scratch_->Remove(t, kMadeBlob);
    return made;
  }

  // Appends points [first, first + n) of tile t to `out` (which carries normals and features).
  Status AppendPoints(size_t t, uint64_t first, uint64_t n, PointBatch& out) const {
    if (scratch_ != nullptr) return AppendRecords(t, kSortedBlob, first, n, out);
    const size_t at = out.size();
    out.Resize(at + n);
    const PointBatch& from = points_[t];
    std::copy_n(from.positions().begin() + first, n, out.positions().begin() + at);
    std::copy_n(from.normals().begin() + first, n, out.normals().begin() + at);
    std::copy_n(from.features().begin() + first, n, out.features().begin() + at);
    return Status::Ok();
  }

  // The one tile of a cloud held in memory, when there is no scratch.
  const PointBatch* InMemory(size_t t) const { return scratch_ ? nullptr : &points_[t]; }

  Status PutLengths(size_t t, std::vector<float>&& lengths) {
    if (scratch_ == nullptr) {
      lengths_[t] = std::move(lengths);
      return Status::Ok();
    }
    Written(t);
    const auto* bytes = reinterpret_cast<const uint8_t*>(lengths.data());
    return scratch_->Write(t, kLengthsBlob, {bytes, lengths.size() * sizeof(float)});
  }

  Result<std::vector<float>> Lengths(size_t t, uint64_t spokes) const {
    if (scratch_ == nullptr) return lengths_[t];
    std::vector<float> lengths(spokes);
    PCM_RETURN_IF_ERROR(scratch_->ReadInto(
        t, kLengthsBlob, 0,
        {reinterpret_cast<uint8_t*>(lengths.data()), lengths.size() * sizeof(float)}));
    return lengths;
  }

 private:
  static std::vector<uint8_t> Encode(const PointBatch& points) {
    std::vector<uint8_t> bytes(points.size() * kRecordBytes);
    uint8_t* out = bytes.data();
    for (size_t i = 0; i < points.size(); ++i, out += kRecordBytes) {
      std::memcpy(out, points.positions()[i].data(), sizeof(Vec3f));
      std::memcpy(out + sizeof(Vec3f), points.normals()[i].data(), sizeof(Vec3f));
      out[2 * sizeof(Vec3f)] = static_cast<uint8_t>(points.features()[i]);
    }
    return bytes;
  }

  // Appends records [first, first + n) of blob `name` of tile t to `out`.
  Status AppendRecords(size_t t, const char* name, uint64_t first, uint64_t n,
                       PointBatch& out) const {
    std::vector<uint8_t> bytes(n * kRecordBytes);
    PCM_RETURN_IF_ERROR(scratch_->ReadInto(t, name, first * kRecordBytes, bytes));
    const size_t at = out.size();
    out.Resize(at + n);
    const uint8_t* in = bytes.data();
    for (size_t i = at; i < at + n; ++i, in += kRecordBytes) {
      std::memcpy(out.positions()[i].data(), in, sizeof(Vec3f));
      std::memcpy(out.normals()[i].data(), in + sizeof(Vec3f), sizeof(Vec3f));
      out.features()[i] = static_cast<Feature>(in[2 * sizeof(Vec3f)]);
    }
    return Status::Ok();
  }

  void Written(size_t t) {
    const std::lock_guard<std::mutex> lock(mutex_);
    written_.push_back(t);
  }

  TileScratch* scratch_;
  std::vector<PointBatch> points_;
  std::vector<std::vector<float>> lengths_;
  std::vector<Made> made_;
  std::mutex mutex_;
  std::vector<size_t> written_;  // under mutex_
};

// A tile's share of a round: its leaves and two rings of leaves around them, their points in
// global leaf order, and their tree.
struct TileNeighbourhood {
  PointBatch points{kTagged};
  std::optional<Octree> tree;
  uint32_t own_begin = 0;
  uint32_t own_end = 0;
  std::vector<uint32_t> fan_leaves;  // RoundView::fan_leaves
};

// The whole round's leaves, in Morton order over all tiles, each begin a global point index.
class RoundLeaves {
 public:
  RoundLeaves(Octree tree, std::vector<size_t> first_leaf, std::vector<uint64_t> first_point)
      : tree_(std::move(tree)),
        first_leaf_(std::move(first_leaf)),
        first_point_(std::move(first_point)) {}

  const Octree& tree() const { return tree_; }
  size_t tiles() const { return first_leaf_.size() - 1; }
  size_t FirstLeaf(size_t t) const { return first_leaf_[t]; }
  size_t EndLeaf(size_t t) const { return first_leaf_[t + 1]; }
  uint64_t FirstPoint(size_t t) const { return first_point_[t]; }
  size_t TileOfLeaf(size_t leaf) const {
    return static_cast<size_t>(std::upper_bound(first_leaf_.begin(), first_leaf_.end(), leaf) -
                               first_leaf_.begin()) -
           1;
  }

  // Gathers tile t's neighbourhood from `store`.
  Result<TileNeighbourhood> Gather(size_t t, const RoundStore& store) const {
    const auto own_begin = static_cast<uint32_t>(FirstLeaf(t));
    const auto own_end = static_cast<uint32_t>(EndLeaf(t));
    auto own = [&](uint32_t leaf) { return leaf >= own_begin && leaf < own_end; };
    std::vector<uint32_t> ring, adjacent;
    for (uint32_t i = own_begin; i < own_end; ++i) {
      tree_.Adjacent(i, adjacent);
      for (const uint32_t j : adjacent) {
        if (!own(j)) ring.push_back(j);
      }
    }
    SortUnique(ring);
    std::vector<uint32_t> halo = ring;
    for (const uint32_t i : ring) {
      tree_.Adjacent(i, adjacent);
      for (const uint32_t j : adjacent) {
        if (!own(j)) halo.push_back(j);
      }
    }
    SortUnique(halo);
    const size_t before = std::lower_bound(halo.begin(), halo.end(), own_begin) - halo.begin();
    std::vector<uint32_t> order(halo.begin(), halo.begin() + static_cast<std::ptrdiff_t>(before));
    for (uint32_t i = own_begin; i < own_end; ++i) order.push_back(i);
    order.insert(order.end(), halo.begin() + static_cast<std::ptrdiff_t>(before), halo.end());

    TileNeighbourhood out;
    out.own_begin = static_cast<uint32_t>(before);
    out.own_end = static_cast<uint32_t>(before + (own_end - own_begin));
    const auto all = tree_.leaves();
    uint64_t total = 0;
    for (const uint32_t i : order) total += all[i].count;
    out.points.Reserve(total);
    // The own leaves and the ring beside them get fans; order ascends, so ring leaves are found
    // in it by bisection.
    for (uint32_t i = out.own_begin; i < out.own_end; ++i) out.fan_leaves.push_back(i);
    for (const uint32_t i : ring) {
      out.fan_leaves.push_back(
          static_cast<uint32_t>(std::lower_bound(order.begin(), order.end(), i) - order.begin()));
    }
    std::sort(out.fan_leaves.begin(), out.fan_leaves.end());
    std::vector<Leaf> leaves;
    leaves.reserve(order.size());
    // Runs of consecutive leaves of one tile are consecutive points there: one read each.
    for (size_t k = 0; k < order.size();) {
      const size_t u = TileOfLeaf(order[k]);
      size_t end = k + 1;
      while (end < order.size() && order[end] == order[end - 1] + 1 && order[end] < EndLeaf(u)) {
        ++end;
      }
      const Leaf& first = all[order[k]];
      const Leaf& last = all[order[end - 1]];
      const auto local = static_cast<uint32_t>(out.points.size());
      PCM_RETURN_IF_ERROR(store.AppendPoints(u, first.begin - FirstPoint(u),
                                             last.begin + last.count - first.begin, out.points));
      for (size_t m = k; m < end; ++m) {
        const Leaf& l = all[order[m]];
        leaves.push_back({l.key, local + (l.begin - first.begin), l.count});
      }
      k = end;
    }
    out.tree = Octree::FromLeaves(tree_.root(), std::move(leaves));
    return out;
  }

 private:
  static void SortUnique(std::vector<uint32_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  Octree tree_;
  std::vector<size_t> first_leaf_;
  std::vector<uint64_t> first_point_;
};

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
  if (!points.attributes().normals) {
    return FailedPreconditionError(
        "the cloud has no normals: refine needs the oriented normals pcm simplify writes");
  }
  if (!points.attributes().features) {
    PointBatch tagged(kTagged);
    tagged.Reserve(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      tagged.Append(points.positions()[i], points.normals()[i], Feature::kFlat);
    }
    points = std::move(tagged);
  }
  for (const Vec3f& n : points.normals()) {
    if (!(std::abs(n.squaredNorm() - 1) < 1e-2f)) {
      return InvalidArgumentError("the cloud's normals must be unit vectors");
    }
  }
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
          const RoundFans fans = refine_internal::BuildRoundFans(view, options.fan);
          spokes[t] = fans.spokes();
          RoundStore::Made made;
          made.points.Resize(spokes[t]);
          made.moved.resize(spokes[t]);
          moved[t] = refine_internal::MakeRoundPoints(view, fans, {}, made.points.positions(),
                                                      made.points.normals(), made.points.features(),
                                                      made.moved);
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
    const RoundFans fans = refine_internal::BuildRoundFans(view, options.fan);
    spokes[t] = fans.spokes();
    const uint32_t first = view.FirstOwnPoint(), end = view.EndOwnPoint();
    const size_t own = end - first;
    PointBatch out(kTagged);
    out.Resize(own + spokes[t]);
    std::copy(view.positions.begin() + first, view.positions.begin() + end,
              out.positions().begin());
    std::copy(view.normals.begin() + first, view.normals.begin() + end, out.normals().begin());
    std::copy(view.features.begin() + first, view.features.begin() + end, out.features().begin());
    moved[t] =
        refine_internal::MakeRoundPoints(view, fans, {}, out.positions().subspan(own),
                                         out.normals().subspan(own), out.features().subspan(own));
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
        PointBatch added(kTagged);
        added.Resize(both.size() - own);
        std::copy(both.positions().begin() + own, both.positions().end(),
                  added.positions().begin());
        std::copy(both.normals().begin() + own, both.normals().end(), added.normals().begin());
        std::copy(both.features().begin() + own, both.features().end(), added.features().begin());
        both.Resize(own);
        result.box.Extend(BoundingBox(both.positions()));
        result.box.Extend(BoundingBox(added.positions()));
        for (const Feature f : added.features()) ++result.added_by_feature[static_cast<int>(f)];
        result.round.added += added.size();
        return output(t, std::move(both), std::move(added));
      },
      context));
  for (size_t t = 0; t < n; ++t) {
    result.round.candidates += spokes[t];
    result.moved_sum += moved[t];
  }
  return result;
}

}  // namespace pcm
