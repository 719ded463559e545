#include "core/simplify/flat_grid.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <queue>
#include <unordered_map>
#include <utility>

#include <tbb/enumerable_thread_specific.h>

#include "core/base/prefault.h"
#include "core/simplify/farthest_spread.h"
#include "core/simplify/grid_cells.h"

namespace pcm {
namespace {

using simplify_internal::CellBox;
using simplify_internal::CellIndex;
using simplify_internal::FarthestPointSpread;
using simplify_internal::GatherOn;
using simplify_internal::GatherTileCells;
using simplify_internal::Grid;
using simplify_internal::GridPoints;
using simplify_internal::kNoCell;
using simplify_internal::kNoKey;
using simplify_internal::TileCells;

// Cells per root side at density 1; denser cells are sqrt(3) times smaller, within 20 bits.
constexpr double kMaxCellsPerSide = 600'000;
constexpr int kMaxSearchPasses = 10;
constexpr double kFirstGuessScale = 1.15;  // sqrt(1.33)

// A cell that may straddle tiles, merged over all of them.
struct SharedCell {
  CellBox box;
  uint32_t members = 0;
  uint32_t nearest_distance = ~uint32_t{0};
  uint64_t nearest_point = ~uint64_t{0};  // global index
  uint32_t kept = 1;
};

// How many points each cell keeps beyond one: the points the grid's rounding left over go to the
// fullest cells, one at a time to the cell with the most points per kept point (ties: the smaller
// cell key, so that the choice does not depend on how cells were numbered or tiled).
struct ExtraRule {
  // The usual case, fewer extras than cells that can take one: one each to the fullest cells,
  // those above `above` points and those of `tie_members` points whose key is in `tie_keys`.
  uint32_t above = std::numeric_limits<uint32_t>::max();
  uint32_t tie_members = 0;
  std::vector<uint64_t> tie_keys;  // ascending
  // Otherwise the cells keeping more than one, by key (ascending).
  bool listed = false;
  std::vector<std::pair<uint64_t, uint32_t>> kept;

  uint32_t KeptOf(uint64_t key, uint32_t members) const {
    if (listed) {
      const auto it =
          std::lower_bound(kept.begin(), kept.end(), std::pair<uint64_t, uint32_t>{key, 0});
      return it != kept.end() && it->first == key ? it->second : 1;
    }
    if (members > above) return 2;
    if (members == tie_members && std::binary_search(tie_keys.begin(), tie_keys.end(), key))
      return 2;
    return 1;
  }
};

// The listed case of ExtraRule: (key, members) of every cell that can keep another point.
std::vector<std::pair<uint64_t, uint32_t>> KeptByPriority(
    std::vector<std::pair<uint64_t, uint32_t>> open, uint64_t extra) {
  std::vector<uint32_t> kept(open.size(), 1);
  using Entry = std::pair<double, uint32_t>;  // (points per kept point after one more, cell)
  auto priority = [&](uint32_t c) { return double(open[c].second) / (kept[c] + 1); };
  auto later = [&](const Entry& a, const Entry& b) {
    return a.first < b.first || (a.first == b.first && open[a.second].first > open[b.second].first);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
  for (uint32_t c = 0; c < open.size(); ++c) queue.emplace(priority(c), c);
  for (uint64_t given = 0; given < extra && !queue.empty(); ++given) {
    const uint32_t c = queue.top().second;
    queue.pop();
    if (++kept[c] < open[c].second) queue.emplace(priority(c), c);
  }
  std::vector<std::pair<uint64_t, uint32_t>> out;
  for (uint32_t c = 0; c < open.size(); ++c) {
    if (kept[c] > 1) out.emplace_back(open[c].first, kept[c]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The keys of the inside cells holding most points, enough to settle which of the cells tied at
// ExtraRule::tie_members take an extra point without another pass over the tiles: every inside
// cell with more members than a floor, which rises while more than `extra` cells lie above it
// (the tie then lies above it too). Memory: about `extra` keys and one size's cells.
class FullestCells {
 public:
  explicit FullestCells(uint64_t extra) : extra_(extra) {}

  void Add(uint32_t members, uint64_t key) {
    if (members <= floor_ || extra_ == 0) return;
    by_members_[members].push_back(key);
    ++stored_;
    while (!by_members_.empty()) {
      const auto lowest = by_members_.begin();
      if (stored_ - lowest->second.size() < extra_) break;
      floor_ = lowest->first;
      stored_ -= lowest->second.size();
      by_members_.erase(lowest);
    }
  }
  // The inside cells of `members` members. REQUIRES: members is the tie (above every floor).
  std::vector<uint64_t> Take(uint32_t members) {
    const auto it = by_members_.find(members);
    return it == by_members_.end() ? std::vector<uint64_t>{} : std::move(it->second);
  }

 private:
  uint64_t extra_;
  uint32_t floor_ = 1;  // a cell of one member cannot keep more
  uint64_t stored_ = 0;
  std::map<uint32_t, std::vector<uint64_t>> by_members_;
};

// The sizes of the cells of one grid, merged over all tiles: what the extra points are planned
// from. Cells inside a tile are tallied; those that may straddle tiles are kept whole.
struct CellSizes {
  // REQUIRES: extra_bound at least the extra points the grid will have (FullestCells).
  explicit CellSizes(uint64_t extra_bound) : fullest(extra_bound) {}

  void AddInside(uint64_t key, uint32_t members) {
    ++inside;
    if (members >= inside_by_members.size()) inside_by_members.resize(members + 1, 0);
    ++inside_by_members[members];
    fullest.Add(members, key);
  }
  void AddShared(uint64_t key, const CellBox& box, uint32_t members) {
    SharedCell& cell = shared[key];
    cell.box.Extend(box);
    cell.members += members;
  }
  uint64_t cells() const { return inside + shared.size(); }
  // (members, cells) over all cells, ascending.
  std::vector<std::pair<uint32_t, uint64_t>> Histogram() const {
    std::vector<uint64_t> by_members = inside_by_members;
    for (const auto& [key, cell] : shared) {
      if (cell.members >= by_members.size()) by_members.resize(cell.members + 1, 0);
      ++by_members[cell.members];
    }
    std::vector<std::pair<uint32_t, uint64_t>> histogram;
    for (uint32_t members = 0; members < by_members.size(); ++members) {
      if (by_members[members] > 0) histogram.emplace_back(members, by_members[members]);
    }
    return histogram;
  }

  uint64_t inside = 0;
  std::vector<uint64_t> inside_by_members;  // cells by their members
  FullestCells fullest;                     // of the inside cells
  std::unordered_map<uint64_t, SharedCell> shared;
};

}  // namespace

struct FlatGridPlan::State {
  Cube root;
  size_t tiles = 0;
  bool all = false;
  bool none = false;
  double cells_per_side = 1;
  double cells_per_point = 0;  // about: the points to keep over the grid points
  ExtraRule extras;
  std::unordered_map<uint64_t, SharedCell> shared;  // cells that may straddle tiles
  std::vector<uint64_t> shared_chosen;              // their chosen points, global, ascending
  std::optional<TileCells> cells;                   // a single tile's, on the final grid

  Grid grid() const { return Grid(root, cells_per_side); }
  bool one_tile() const { return tiles == 1; }
};

namespace {

using State = FlatGridPlan::State;

// Tallies the cells of the grid over all tiles into `sizes`. With one tile, keeps its cells (with
// boxes) in `state`; tiles of many are gathered concurrently, each on one thread.
Status CountCells(State& state, const Grid& grid, const GridTileVisitor& for_each_tile,
                  CellSizes& sizes) {
  auto tally = [&](const TileCells& cells) {
    for (size_t c = 0; c < cells.size(); ++c) {
      if (cells.inside[c]) {
        sizes.AddInside(cells.keys[c], cells.members[c]);
      } else {
        sizes.AddShared(cells.keys[c], cells.boxes[c], cells.members[c]);
      }
    }
  };
  if (state.one_tile()) {
    return for_each_tile(TileOrder::kInOrder, [&](const GridTile& tile) {
      TileCells& cells = state.cells ? *state.cells : state.cells.emplace();
      GatherTileCells(tile, grid, state.root, true, GatherOn::kAllThreads, state.cells_per_point,
                      cells);
      tally(cells);
      return Status::Ok();
    });
  }
  // The tally does not depend on the order tiles come in (FullestCells, CellBox::Extend).
  tbb::enumerable_thread_specific<TileCells> buffers;  // a tile's cells, tile after tile
  std::mutex tallying;
  return for_each_tile(TileOrder::kConcurrent, [&](const GridTile& tile) {
    TileCells& cells = buffers.local();
    GatherTileCells(tile, grid, state.root, false, GatherOn::kThisThread, state.cells_per_point,
                    cells);
    const std::lock_guard<std::mutex> lock(tallying);
    tally(cells);
    return Status::Ok();
  });
}

// The cells per side whose cell count is the largest not above `count` (or the finest grid),
// with its cells' sizes. Cell counts grow about as the square of cells per side on a surface: a
// secant step in that model, then bisection, until the count is within 0.5 % below the target.
// `area` estimates the grid points' area. Each pass tallies its cells, so the grid chosen in the
// last pass needs no other.
Result<std::pair<double, CellSizes>> SearchCellsPerSide(State& state, uint64_t count,
                                                        uint64_t total, double area,
                                                        const GridTileVisitor& for_each_tile) {
  const Cube& root = state.root;
  // A plane crosses a cube's cells in more cells than its area / side² (measured: 1.33 times as
  // many on the bundled models), so the guess starts that much finer.
  double guess = root.side * std::sqrt(double(count) / std::max(area, 1e-300)) * kFirstGuessScale;
  double below = 0, above = kMaxCellsPerSide;  // cells per side known to give <= / > count
  uint64_t below_cells = 0;
  const uint64_t tolerance = std::max<uint64_t>(1, count / 200);
  CellSizes below_sizes(tolerance);
  bool below_tallied = false;  // below_sizes holds the grid `below`, which is within the tolerance
  double gathered = -1;        // the grid whose cells state.cells holds
  for (int pass = 0; pass < kMaxSearchPasses; ++pass) {
    guess = std::clamp(guess, 1.0, kMaxCellsPerSide);
    if (!(guess > below && guess < above)) guess = 0.5 * (below + above);
    CellSizes sizes(tolerance);
    PCM_RETURN_IF_ERROR(CountCells(state, Grid(root, guess), for_each_tile, sizes));
    const uint64_t cells = sizes.cells();
    gathered = guess;
    if (cells <= count) {
      if (cells >= below_cells) {
        below = guess, below_cells = cells;
        below_tallied = count - cells <= tolerance;
        if (below_tallied) below_sizes = std::move(sizes);
      }
      if (count - cells <= tolerance || guess >= kMaxCellsPerSide) break;
    } else {
      above = guess;
    }
    guess *= std::sqrt(double(count) / double(cells));
    if (cells >= total) guess = 0.5 * (below + above);  // every point alone: halve
  }
  if (below == 0) below = 1.0;
  if (below_tallied && (!state.one_tile() || gathered == below)) {
    return std::pair<double, CellSizes>(below, std::move(below_sizes));
  }
  // Tallied again: the extras are bounded by what the grid's count left (all of `count` when the
  // grid was never counted, which happens only at one cell per side).
  CellSizes sizes(count - std::min(count, below_cells));
  PCM_RETURN_IF_ERROR(CountCells(state, Grid(root, below), for_each_tile, sizes));
  return std::pair<double, CellSizes>(below, std::move(sizes));
}

// Calls visit(cell key, members, inside) for every cell of every tile on the final grid; a cell
// straddling tiles is visited once per tile holding some of it, with that tile's share.
Status ForEachCell(State& state, const GridTileVisitor& for_each_tile,
                   const std::function<void(const TileCells&, size_t)>& visit) {
  if (state.one_tile()) {
    for (size_t c = 0; c < state.cells->size(); ++c) visit(*state.cells, c);
    return Status::Ok();
  }
  const Grid grid = state.grid();
  TileCells cells;  // reused tile after tile
  return for_each_tile(TileOrder::kInOrder, [&](const GridTile& tile) {
    GatherTileCells(tile, grid, state.root, false, GatherOn::kAllThreads, state.cells_per_point,
                    cells);
    for (size_t c = 0; c < cells.size(); ++c) visit(cells, c);
    return Status::Ok();
  });
}

// Decides ExtraRule from the cells' sizes: `cells` cells in all, `count` points to keep.
Status PlanExtras(State& state, uint64_t count, uint64_t cells,
                  const GridTileVisitor& for_each_tile,
                  const std::vector<std::pair<uint32_t, uint64_t>>& histogram,
                  FullestCells& fullest) {
  const uint64_t extra = count - std::min(count, cells);
  if (extra == 0) return Status::Ok();
  uint64_t open = 0;
  for (const auto& [members, n] : histogram) open += members > 1 ? n : 0;
  ExtraRule& rule = state.extras;
  if (extra <= open) {
    // histogram is ascending by members: walk down from the fullest.
    uint64_t taken = 0;
    for (auto it = histogram.rbegin(); it != histogram.rend(); ++it) {
      if (taken + it->second < extra) {
        taken += it->second;
        continue;
      }
      rule.above = it->first;  // the fuller cells all take one ...
      const uint64_t ties = extra - taken;
      if (ties == it->second) {
        rule.above = it->first - 1;  // ... and all of these too
        return Status::Ok();
      }
      rule.tie_members = it->first;  // ... and the `ties` of these with the smallest keys
      std::vector<uint64_t> keys = fullest.Take(rule.tie_members);
      for (const auto& [key, cell] : state.shared) {
        if (cell.members == rule.tie_members) keys.push_back(key);
      }
      std::nth_element(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(ties - 1),
                       keys.end());
      keys.resize(ties);
      std::sort(keys.begin(), keys.end());
      rule.tie_keys = std::move(keys);
      return Status::Ok();
    }
    return Status::Ok();
  }
  std::vector<std::pair<uint64_t, uint32_t>> open_cells;
  PCM_RETURN_IF_ERROR(ForEachCell(state, for_each_tile, [&](const TileCells& t, size_t c) {
    if (t.inside[c] && t.members[c] > 1) open_cells.emplace_back(t.keys[c], t.members[c]);
  }));
  for (const auto& [key, cell] : state.shared) {
    if (cell.members > 1) open_cells.emplace_back(key, cell.members);
  }
  std::sort(open_cells.begin(), open_cells.end());
  rule.listed = true;
  rule.kept = KeptByPriority(std::move(open_cells), extra);
  return Status::Ok();
}

// The chosen points of the cells straddling tiles: each one's point nearest its merged box's
// centre, then the spread points of those keeping more than one.
Status ChooseInSharedCells(State& state, const GridTileVisitor& for_each_tile) {
  const Grid grid = state.grid();
  struct Member {
    uint64_t key;
    uint64_t point;
    Vec3f position;
  };
  std::vector<Member> spread;  // points of shared cells keeping more than one
  // Only points near a tile's faces can lie in a cell that straddles tiles (Grid::Inside wants a
  // cell's margin, in cells of any density, which are at most root side / cells per side): the
  // leaves lying three such cells or more inside their tile are skipped.
  const double margin = 3 * state.root.side / state.cells_per_side;
  std::vector<uint8_t> near_faces;  // the tile's density, zero for the leaves skipped
  PCM_RETURN_IF_ERROR(for_each_tile(TileOrder::kInOrder, [&](const GridTile& tile) {
    const Vec3d tile_min = state.root.NodeMin(tile.key);
    const double tile_side = state.root.CellSide(tile.key.level());
    near_faces.assign(tile.density.begin(), tile.density.end());
    for (size_t i = 0; i < tile.leaves.size(); ++i) {
      if (near_faces[i] == 0) continue;
      const Vec3d leaf_min = state.root.NodeMin(tile.leaves[i].key);
      const double leaf_side = state.root.CellSide(tile.leaves[i].key.level());
      bool deep = true;
      for (int k = 0; k < 3; ++k) {
        deep = deep && leaf_min[k] - tile_min[k] >= margin &&
               (tile_min[k] + tile_side) - (leaf_min[k] + leaf_side) >= margin;
      }
      if (deep) near_faces[i] = 0;
    }
    const GridPoints points(tile.positions, tile.leaves, near_faces);
    points.ForEach([&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(tile.positions[p], d);
      const auto it = state.shared.find(place.key);
      if (it == state.shared.end()) return;
      SharedCell& cell = it->second;
      const uint32_t distance = std::bit_cast<uint32_t>(cell.box.CentreDistance(place.in_cell));
      const uint64_t global = tile.first_point + p;
      if (distance < cell.nearest_distance ||
          (distance == cell.nearest_distance && global < cell.nearest_point)) {
        cell.nearest_distance = distance, cell.nearest_point = global;
      }
      if (cell.kept > 1) spread.push_back({place.key, global, tile.positions[p]});
    });
    return Status::Ok();
  }));
  for (const auto& [key, cell] : state.shared) state.shared_chosen.push_back(cell.nearest_point);
  std::sort(spread.begin(), spread.end(), [](const Member& a, const Member& b) {
    return a.key < b.key || (a.key == b.key && a.point < b.point);
  });
  std::vector<float> distance;
  std::vector<size_t> more;
  for (size_t begin = 0; begin < spread.size();) {
    size_t end = begin;
    while (end < spread.size() && spread[end].key == spread[begin].key) ++end;
    const SharedCell& cell = state.shared.at(spread[begin].key);
    size_t first = begin;
    while (spread[first].point != cell.nearest_point) ++first;
    more.clear();
    FarthestPointSpread(
        end - begin, [&](size_t j) -> const Vec3f& { return spread[begin + j].position; },
        first - begin, cell.kept, distance, more);
    for (size_t j : more) state.shared_chosen.push_back(spread[begin + j].point);
    begin = end;
  }
  std::sort(state.shared_chosen.begin(), state.shared_chosen.end());
  return Status::Ok();
}

}  // namespace

void GridExtent::Add(std::span<const Leaf> leaves, std::span<const uint8_t> density) {
  for (size_t i = 0; i < leaves.size(); ++i) {
    if (density[i] == 0) continue;
    density_by_level_[leaves[i].key.level()] += density[i];
    points_ += leaves[i].count;
  }
}

void GridExtent::Add(const GridExtent& other) {
  points_ += other.points_;
  for (size_t level = 0; level < density_by_level_.size(); ++level) {
    density_by_level_[level] += other.density_by_level_[level];
  }
}

double GridExtent::Area(const Cube& root) const {
  double area = 0;
  for (size_t level = 0; level < density_by_level_.size(); ++level) {
    const double side = root.CellSide(static_cast<int>(level));
    area += side * side * double(density_by_level_[level]);
  }
  return area;
}

FlatGridPlan::FlatGridPlan(std::unique_ptr<State> state) : state_(std::move(state)) {}
FlatGridPlan::FlatGridPlan(FlatGridPlan&&) noexcept = default;
FlatGridPlan& FlatGridPlan::operator=(FlatGridPlan&&) noexcept = default;
FlatGridPlan::~FlatGridPlan() = default;

Result<FlatGridPlan> FlatGridPlan::Make(const Cube& root, size_t tiles, uint64_t count,
                                        const GridExtent& extent,
                                        const GridTileVisitor& for_each_tile) {
  auto state = std::make_unique<State>();
  state->root = root;
  state->tiles = tiles;
  const uint64_t total = extent.points();
  if (count >= total) {
    state->all = true;
    return FlatGridPlan(std::move(state));
  }
  if (count == 0) {
    state->none = true;
    return FlatGridPlan(std::move(state));
  }
  state->cells_per_point = double(count) / double(total);
  PCM_ASSIGN_OR_RETURN(auto searched,
                       SearchCellsPerSide(*state, count, total, extent.Area(root), for_each_tile));
  state->cells_per_side = searched.first;
  CellSizes& sizes = searched.second;
  const std::vector<std::pair<uint32_t, uint64_t>> histogram = sizes.Histogram();
  const uint64_t cells = sizes.cells();
  state->shared = std::move(sizes.shared);
  PCM_RETURN_IF_ERROR(PlanExtras(*state, count, cells, for_each_tile, histogram, sizes.fullest));
  if (!state->shared.empty()) {
    for (auto& [key, cell] : state->shared) cell.kept = state->extras.KeptOf(key, cell.members);
    PCM_RETURN_IF_ERROR(ChooseInSharedCells(*state, for_each_tile));
  }
  return FlatGridPlan(std::move(state));
}

std::vector<uint32_t> FlatGridPlan::SelectIn(const GridTile& tile) {
  State& state = *state_;
  const GridPoints points(tile.positions, tile.leaves, tile.density);
  std::vector<uint32_t> chosen;
  if (state.all) {
    chosen.reserve(points.total);
    points.ForEach([&](uint32_t p, uint8_t) { chosen.push_back(p); });
    return chosen;
  }
  if (state.none) return chosen;
  const Grid grid = state.grid();
  // A single tile takes the cells the plan kept (freed when this returns, before the caller makes
  // its output); a tile of many gathers its own.
  std::optional<TileCells> gathered;
  if (state.one_tile()) {
    gathered = std::move(state.cells);
    state.cells.reset();
  } else {
    gathered = GatherTileCells(tile, grid, state.root, false, GatherOn::kAllThreads,
                               state.cells_per_point);
  }
  const TileCells& cells = *gathered;
  const size_t count = cells.size();
  std::vector<uint32_t> kept(count, 0);
  for (size_t c = 0; c < count; ++c) {
    if (cells.inside[c]) kept[c] = state.extras.KeptOf(cells.keys[c], cells.members[c]);
  }
  // One pass: each inside cell's point nearest its box's centre (ties: the first point), as the
  // smallest (distance bits, point) pair, which orders as the distance since distances are not
  // negative; and the points of cells keeping more than one.
  std::vector<std::atomic<uint64_t>> nearest(count);
  for (auto& n : nearest) n.store(~uint64_t{0}, std::memory_order_relaxed);
  std::vector<std::pair<uint32_t, uint32_t>> grouped;  // (cell, point)
  std::mutex merge;
  points.ForChunks([&](size_t c) {
    uint64_t last_key = kNoKey;
    uint32_t cell = kNoCell;
    std::vector<std::pair<uint32_t, uint32_t>> local;
    points.ForEachIn(c, [&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(tile.positions[p], d);
      if (place.key != last_key) cell = cells.index.Find(place.key), last_key = place.key;
      if (kept[cell] == 0) return;  // straddles the tile: chosen in Make
      const uint64_t candidate =
          uint64_t{std::bit_cast<uint32_t>(cells.boxes[cell].CentreDistance(place.in_cell))} << 32 |
          p;
      uint64_t best = nearest[cell].load(std::memory_order_relaxed);
      while (candidate < best &&
             !nearest[cell].compare_exchange_weak(best, candidate, std::memory_order_relaxed)) {
      }
      if (kept[cell] > 1) local.emplace_back(cell, p);
    });
    if (local.empty()) return;
    const std::lock_guard<std::mutex> lock(merge);
    grouped.insert(grouped.end(), local.begin(), local.end());
  });
  std::vector<uint32_t> first(count, kNoCell);
  for (size_t c = 0; c < count; ++c) {
    if (kept[c] == 0) continue;
    first[c] = static_cast<uint32_t>(nearest[c].load());
    chosen.push_back(first[c]);
  }
  std::vector<std::atomic<uint64_t>>().swap(nearest);
  std::sort(grouped.begin(), grouped.end());
  std::vector<float> distance;
  std::vector<size_t> more;
  for (size_t begin = 0; begin < grouped.size();) {
    const uint32_t c = grouped[begin].first;
    size_t end = begin;
    while (end < grouped.size() && grouped[end].first == c) ++end;
    size_t at = begin;
    while (grouped[at].second != first[c]) ++at;
    more.clear();
    FarthestPointSpread(
        end - begin,
        [&](size_t j) -> const Vec3f& { return tile.positions[grouped[begin + j].second]; },
        at - begin, kept[c], distance, more);
    for (size_t j : more) chosen.push_back(grouped[begin + j].second);
    begin = end;
  }
  const uint64_t end_point = tile.first_point + tile.positions.size();
  const auto from =
      std::lower_bound(state.shared_chosen.begin(), state.shared_chosen.end(), tile.first_point);
  for (auto it = from; it != state.shared_chosen.end() && *it < end_point; ++it) {
    chosen.push_back(static_cast<uint32_t>(*it - tile.first_point));
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace pcm
