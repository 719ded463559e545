#include "core/simplify/flat_grid.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <mutex>
#include <queue>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/base/prefault.h"

namespace pcm {
namespace {

constexpr uint64_t kNoKey = ~uint64_t{0};
constexpr uint32_t kNoCell = std::numeric_limits<uint32_t>::max();
constexpr int kAxisBits = 20;
constexpr uint64_t kAxisMax = (uint64_t{1} << kAxisBits) - 1;
// Cells per root side at density 1; denser cells are sqrt(3) times smaller, within 20 bits.
constexpr double kMaxCellsPerSide = 600'000;
constexpr int kMaxSearchPasses = 10;
constexpr double kFirstGuessScale = 1.15;  // sqrt(1.33)

// Open-addressing map from cell keys to dense cell indices, numbered in order of first insertion.
// Linear probing over a table 1.6 times the expected size (any size: slots by multiply-shift).
// Points arrive in Morton order, so runs of them share a cell: the last cell found is remembered.
class CellIndex {
 public:
  void Clear(size_t expected) {
    const size_t capacity = std::max<size_t>(1024, expected + expected / 2 + expected / 10);
    AssignForWriting(slots_, capacity, Entry{});
    size_ = 0;
    last_ = Entry{};
  }
  size_t size() const { return size_; }

  uint32_t Insert(uint64_t key) {
    if (key == last_.key) return last_.cell;
    if (5 * (size_ + 1) > 4 * slots_.size()) Grow();  // load at most 0.8
    size_t slot = Slot(key);
    while (slots_[slot].key != kNoKey) {
      if (slots_[slot].key == key) return (last_ = slots_[slot]).cell;
      slot = Next(slot);
    }
    slots_[slot] = Entry{key, static_cast<uint32_t>(size_++)};
    return (last_ = slots_[slot]).cell;
  }

  uint32_t Find(uint64_t key) const {
    for (size_t slot = Slot(key); slots_[slot].key != kNoKey; slot = Next(slot)) {
      if (slots_[slot].key == key) return slots_[slot].cell;
    }
    return kNoCell;
  }

  // Calls visit(key, cell) for every cell, in slot order.
  template <typename Visit>
  void ForEach(Visit visit) const {
    for (const Entry& e : slots_) {
      if (e.key != kNoKey) visit(e.key, e.cell);
    }
  }

 private:
#pragma pack(push, 4)  // 12 bytes a slot, not 16
  struct Entry {
    uint64_t key = kNoKey;
    uint32_t cell = kNoCell;
  };
#pragma pack(pop)
  size_t Slot(uint64_t key) const {
    key ^= key >> 31;  // splitmix64's finaliser
    key *= 0x7fb5d329728ea185ULL;
    key ^= key >> 27;
    key *= 0x81dadef4bc2dd44dULL;
    key ^= key >> 33;
    return static_cast<size_t>((static_cast<unsigned __int128>(key) * slots_.size()) >> 64);
  }
  size_t Next(size_t slot) const { return slot + 1 == slots_.size() ? 0 : slot + 1; }
  void Grow() {
    std::vector<Entry> old;
    AssignForWriting(old, 2 * slots_.size(), Entry{});
    old.swap(slots_);
    for (const Entry& e : old) {
      if (e.key == kNoKey) continue;
      size_t slot = Slot(e.key);
      while (slots_[slot].key != kNoKey) slot = Next(slot);
      slots_[slot] = e;
    }
  }

  std::vector<Entry> slots_ = std::vector<Entry>(1024);
  size_t size_ = 0;
  Entry last_;
};

// A grid of `cells_per_side` cells along the root cube's side for density-1 points, and
// sqrt(density) times more for denser ones. The density is part of the key: regions of
// different density are gridded separately.
class Grid {
 public:
  Grid(const Cube& root, double cells_per_side) : origin_(root.min) {
    for (int d = 1; d <= 3; ++d) scale_[d] = cells_per_side * std::sqrt(double(d)) / root.side;
  }

  // A point's cell, and where it lies in the cell in 1/65535ths of the cell's side per axis.
  struct Place {
    uint64_t key = 0;
    std::array<uint16_t, 3> in_cell{};
  };
  Place Locate(const Vec3f& p, uint8_t density) const {
    const double scale = scale_[density];
    Place place;
    place.key = uint64_t{density} << (3 * kAxisBits);
    for (int k = 0; k < 3; ++k) {
      const double at = (double(p[k]) - origin_[k]) * scale;
      const double cell = std::clamp(std::floor(at), 0.0, double(kAxisMax));
      place.key |= static_cast<uint64_t>(cell) << (k * kAxisBits);
      place.in_cell[k] = static_cast<uint16_t>(std::clamp((at - cell) * 65535.0, 0.0, 65535.0));
    }
    return place;
  }

 private:
  Vec3d origin_;
  double scale_[4] = {0, 0, 0, 0};
};

// The bounding box of a cell's points, in the cell's own 16-bit coordinates (Grid::Place).
struct CellBox {
  std::array<uint16_t, 3> lo = {65535, 65535, 65535};
  std::array<uint16_t, 3> hi = {0, 0, 0};
  void Extend(const std::array<uint16_t, 3>& q) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  }
  void Extend(const CellBox& other) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], other.lo[k]), hi[k] = std::max(hi[k], other.hi[k]);
    }
  }
  // Squared distance from q to the box centre, in the cell's units.
  float CentreDistance(const std::array<uint16_t, 3>& q) const {
    float sum = 0;
    for (int k = 0; k < 3; ++k) {
      const float d = float(q[k]) - 0.5f * (float(lo[k]) + float(hi[k]));
      sum += d * d;
    }
    return sum;
  }
};

// Consecutive leaves holding about this many grid points are one task.
constexpr uint64_t kChunkPoints = 1 << 15;

// The grid's points: which leaves, cut into chunks of consecutive leaves for parallel passes.
struct GridPoints {
  std::span<const Vec3f> positions;
  std::span<const Leaf> leaves;
  std::span<const uint8_t> density;
  std::vector<size_t> chunk_begin;  // leaf index where each chunk starts; last entry = leaves
  uint64_t total = 0;

  GridPoints(std::span<const Vec3f> p, std::span<const Leaf> l, std::span<const uint8_t> d)
      : positions(p), leaves(l), density(d) {
    uint64_t in_chunk = 0;
    for (size_t i = 0; i < leaves.size(); ++i) {
      if (density[i] == 0) continue;
      if (chunk_begin.empty() || in_chunk >= kChunkPoints) chunk_begin.push_back(i), in_chunk = 0;
      in_chunk += leaves[i].count;
      total += leaves[i].count;
    }
    chunk_begin.push_back(leaves.size());
  }
  size_t chunks() const { return chunk_begin.size() - 1; }

  // Calls visit(point index, density) for every grid point of chunk `c`, in order.
  template <typename Visit>
  void ForEachIn(size_t c, Visit visit) const {
    for (size_t i = chunk_begin[c]; i < chunk_begin[c + 1]; ++i) {
      if (density[i] == 0) continue;
      for (uint32_t p = leaves[i].begin; p < leaves[i].begin + leaves[i].count; ++p) {
        visit(p, density[i]);
      }
    }
  }
  template <typename Visit>
  void ForEach(Visit visit) const {
    for (size_t c = 0; c < chunks(); ++c) ForEachIn(c, visit);
  }
  // Runs body(chunk) for every chunk, in parallel.
  template <typename Body>
  void ForChunks(Body body) const {
    tbb::parallel_for(size_t{0}, chunks(), body);
  }
};

// The occupied cells: their index and, when `boxes` is given, their points' boxes and counts.
// Chunks are gathered in parallel into local tables, each merged into `index` as it finishes,
// so cell numbers depend on scheduling; nothing chosen from them does.
size_t GatherCells(const GridPoints& points, const Grid& grid, size_t expected, CellIndex& index,
                   std::vector<CellBox>* boxes, std::vector<uint32_t>* members) {
  index.Clear(expected);
  if (boxes) {
    boxes->clear();
    members->clear();
    // Not doubling as they grow: about `expected` cells will come.
    ReserveForWriting(*boxes, expected);
    ReserveForWriting(*members, expected);
  }
  std::mutex merge;
  struct Local {
    CellIndex index;
    std::vector<CellBox> boxes;
    std::vector<uint32_t> members;
  };
  tbb::enumerable_thread_specific<Local> locals;
  points.ForChunks([&](size_t c) {
    Local& local = locals.local();
    local.index.Clear(kChunkPoints / 4);
    local.boxes.clear();
    local.members.clear();
    points.ForEachIn(c, [&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(points.positions[p], d);
      const uint32_t cell = local.index.Insert(place.key);
      if (!boxes) return;
      if (cell == local.boxes.size()) local.boxes.emplace_back(), local.members.push_back(0);
      local.boxes[cell].Extend(place.in_cell);
      ++local.members[cell];
    });
    const std::lock_guard<std::mutex> lock(merge);
    local.index.ForEach([&](uint64_t key, uint32_t cell) {
      const uint32_t global = index.Insert(key);
      if (!boxes) return;
      if (global == boxes->size()) boxes->emplace_back(), members->push_back(0);
      (*boxes)[global].Extend(local.boxes[cell]);
      (*members)[global] += local.members[cell];
    });
  });
  return index.size();
}

// The cells per side whose cell count is the largest not above `count` (or the finest grid).
// Cell counts grow about as the square of cells per side on a surface: a secant step in that
// model, then bisection, until the count is within 0.5 % below the target.
// The cells per side whose cell count is the largest not above `count` (or the finest grid).
// Cell counts grow about as the square of cells per side on a surface: a secant step in that
// model, then bisection, until the count is within 0.5 % below the target. Leaves `index`,
// `boxes` and `members` holding the cells of the grid returned.
double SearchCellsPerSide(const GridPoints& points, const Cube& root, uint64_t count,
                          CellIndex& index, std::vector<CellBox>& boxes,
                          std::vector<uint32_t>& members) {
  // First guess: the leaves' squared sides estimate the area per point.
  double area = 0;
  for (size_t i = 0; i < points.leaves.size(); ++i) {
    if (points.density[i] == 0) continue;
    const double side = root.CellSide(points.leaves[i].key.level());
    area += side * side * points.density[i];
  }
  // A plane crosses a cube's cells in more cells than its area / side² (measured: 1.33 times as
  // many on the bundled models), so the guess starts that much finer.
  double guess = root.side * std::sqrt(double(count) / std::max(area, 1e-300)) * kFirstGuessScale;
  double below = 0, above = kMaxCellsPerSide;  // cells per side known to give <= / > count
  uint64_t below_cells = 0;
  double gathered = -1;  // the grid whose cells `index` holds
  const uint64_t tolerance = std::max<uint64_t>(1, count / 200);
  for (int pass = 0; pass < kMaxSearchPasses; ++pass) {
    guess = std::clamp(guess, 1.0, kMaxCellsPerSide);
    if (!(guess > below && guess < above)) guess = 0.5 * (below + above);
    const uint64_t cells = GatherCells(points, Grid(root, guess), count, index, &boxes, &members);
    gathered = guess;
    if (cells <= count) {
      if (cells >= below_cells) below = guess, below_cells = cells;
      if (count - cells <= tolerance || guess >= kMaxCellsPerSide) break;
    } else {
      above = guess;
    }
    guess *= std::sqrt(double(count) / double(cells));
    if (cells >= points.total) guess = 0.5 * (below + above);  // every point alone: halve
  }
  if (below == 0) below = 1.0;
  if (gathered != below) GatherCells(points, Grid(root, below), count, index, &boxes, &members);
  return below;
}

// How many points each cell keeps: one, and the points the grid's rounding left over to the
// fullest cells, one at a time to the cell with the most points per kept point (ties: the smaller
// cell key, so that the choice does not depend on how cells were numbered).
std::vector<uint32_t> KeptPerCell(const CellIndex& index, std::span<const uint32_t> members,
                                  uint64_t extra) {
  const size_t cells = members.size();
  std::vector<uint32_t> kept(cells, 1);
  if (extra == 0) return kept;
  std::vector<uint64_t> key(cells);
  index.ForEach([&](uint64_t k, uint32_t cell) { key[cell] = k; });
  std::vector<uint32_t> open;  // cells that can keep another point
  for (uint32_t c = 0; c < cells; ++c) {
    if (members[c] > 1) open.push_back(c);
  }
  auto fuller = [&](uint32_t a, uint32_t b) {
    return members[a] > members[b] || (members[a] == members[b] && key[a] < key[b]);
  };
  if (extra <= open.size()) {
    // The usual case, fewer extras than cells that can take one: one each to the fullest cells
    // (the rule below would give a second one first only to cells 1.5 times fuller).
    const auto split = open.begin() + static_cast<std::ptrdiff_t>(extra);
    std::nth_element(open.begin(), split - 1, open.end(), fuller);
    for (auto it = open.begin(); it != split; ++it) ++kept[*it];
    return kept;
  }
  using Entry = std::pair<double, uint32_t>;  // (points per kept point after one more, cell)
  auto priority = [&](uint32_t c) { return double(members[c]) / (kept[c] + 1); };
  auto later = [&](const Entry& a, const Entry& b) {
    return a.first < b.first || (a.first == b.first && key[a.second] > key[b.second]);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
  for (uint32_t c : open) queue.emplace(priority(c), c);
  for (uint64_t given = 0; given < extra && !queue.empty(); ++given) {
    const uint32_t c = queue.top().second;
    queue.pop();
    if (++kept[c] < members[c]) queue.emplace(priority(c), c);
  }
  return kept;
}

// Appends to `chosen` (each cell's first point, by cell) the extra points of the cells keeping
// more than one: each the point of `grouped` (the cell's points, in point order) farthest from
// those the cell keeps.
void AddExtraPoints(std::span<const Vec3f> positions, std::span<const uint32_t> kept,
                    std::span<const std::pair<uint32_t, uint32_t>> grouped,
                    std::vector<uint32_t>& chosen) {
  std::vector<float> distance;
  for (size_t begin = 0; begin < grouped.size();) {
    const uint32_t c = grouped[begin].first;
    size_t end = begin;
    while (end < grouped.size() && grouped[end].first == c) ++end;
    const auto group = grouped.subspan(begin, end - begin);
    distance.assign(group.size(), std::numeric_limits<float>::infinity());
    uint32_t last = chosen[c];  // the cell's first point (cells come first in `chosen`)
    for (uint32_t k = 1; k < kept[c]; ++k) {
      size_t best = 0;
      for (size_t j = 0; j < group.size(); ++j) {
        const float d = (positions[group[j].second] - positions[last]).squaredNorm();
        distance[j] = std::min(distance[j], d);
        if (distance[j] > distance[best]) best = j;
      }
      last = group[best].second;
      distance[best] = -1;  // taken
      chosen.push_back(last);
    }
    begin = end;
  }
}

}  // namespace

std::vector<uint32_t> SelectOnGrid(std::span<const Vec3f> positions, std::span<const Leaf> leaves,
                                   std::span<const uint8_t> density, const Cube& root,
                                   uint64_t count) {
  const GridPoints points(positions, leaves, density);
  std::vector<uint32_t> chosen;
  if (count >= points.total) {
    chosen.reserve(points.total);
    points.ForEach([&](uint32_t p, uint8_t) { chosen.push_back(p); });
    return chosen;
  }
  if (count == 0) return chosen;

  CellIndex index;
  std::vector<CellBox> boxes;
  std::vector<uint32_t> members;
  const Grid grid(root, SearchCellsPerSide(points, root, count, index, boxes, members));
  const size_t cells = members.size();
  const std::vector<uint32_t> kept =
      KeptPerCell(index, members, count - std::min<uint64_t>(count, cells));
  // One pass: each cell's point nearest its box's centre (ties: the first point), as the smallest
  // (distance bits, point) pair, which orders as the distance since distances are not negative;
  // and the points of cells keeping more than one.
  std::vector<std::atomic<uint64_t>> nearest(cells);
  for (auto& n : nearest) n.store(~uint64_t{0}, std::memory_order_relaxed);
  std::vector<std::pair<uint32_t, uint32_t>> grouped;  // (cell, point)
  std::mutex merge;
  points.ForChunks([&](size_t c) {
    uint64_t last_key = kNoKey;
    uint32_t cell = kNoCell;
    std::vector<std::pair<uint32_t, uint32_t>> local;
    points.ForEachIn(c, [&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(positions[p], d);
      if (place.key != last_key) cell = index.Find(place.key), last_key = place.key;
      const uint64_t candidate =
          uint64_t{std::bit_cast<uint32_t>(boxes[cell].CentreDistance(place.in_cell))} << 32 | p;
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
  std::vector<CellBox>().swap(boxes);
  chosen.resize(cells);
  for (size_t c = 0; c < cells; ++c) chosen[c] = static_cast<uint32_t>(nearest[c].load());
  std::vector<std::atomic<uint64_t>>().swap(nearest);
  std::sort(grouped.begin(), grouped.end());
  chosen.reserve(count);
  AddExtraPoints(positions, kept, grouped, chosen);
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace pcm
