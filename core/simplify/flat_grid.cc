#include "core/simplify/flat_grid.h"

#include "core/geometry/box.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace pcm {
namespace {

constexpr uint64_t kNoKey = ~uint64_t{0};
constexpr uint32_t kNoCell = std::numeric_limits<uint32_t>::max();
constexpr int kAxisBits = 20;
constexpr uint64_t kAxisMax = (uint64_t{1} << kAxisBits) - 1;
// Cells per root side at density 1; denser cells are sqrt(3) times smaller, within 20 bits.
constexpr double kMaxCellsPerSide = 600'000;
constexpr int kMaxSearchPasses = 10;

// Open-addressing map from cell keys to dense cell indices, numbered in order of first insertion.
// Linear probing over a table 1.6 times the expected size (any size: slots by multiply-shift).
// Points arrive in Morton order, so runs of them share a cell: the last cell found is remembered.
class CellIndex {
 public:
  void Clear(size_t expected) {
    const size_t capacity = std::max<size_t>(1024, expected + expected / 2 + expected / 10);
    slots_.assign(capacity, Entry{});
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

  uint32_t Find(uint64_t key) {
    if (key == last_.key) return last_.cell;
    for (size_t slot = Slot(key); slots_[slot].key != kNoKey; slot = Next(slot)) {
      if (slots_[slot].key == key) return (last_ = slots_[slot]).cell;
    }
    return kNoCell;
  }

 private:
  struct Entry {
    uint64_t key = kNoKey;
    uint32_t cell = kNoCell;
  };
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
    std::vector<Entry> old(2 * slots_.size());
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
  uint64_t KeyOf(const Vec3f& p, uint8_t density) const {
    const double scale = scale_[density];
    auto axis = [&](int k) {
      const double c = std::floor((double(p[k]) - origin_[k]) * scale);
      return static_cast<uint64_t>(std::clamp(c, 0.0, double(kAxisMax)));
    };
    return axis(0) | axis(1) << kAxisBits | axis(2) << (2 * kAxisBits) |
           uint64_t{density} << (3 * kAxisBits);
  }

 private:
  Vec3d origin_;
  double scale_[4] = {0, 0, 0, 0};
};

// Calls visit(point index, density) for every point of a leaf with nonzero density.
template <typename Visit>
void ForEachGridPoint(std::span<const Leaf> leaves, std::span<const uint8_t> density, Visit visit) {
  for (size_t i = 0; i < leaves.size(); ++i) {
    if (density[i] == 0) continue;
    for (uint32_t p = leaves[i].begin; p < leaves[i].begin + leaves[i].count; ++p) {
      visit(p, density[i]);
    }
  }
}

size_t CountCells(std::span<const Vec3f> positions, std::span<const Leaf> leaves,
                  std::span<const uint8_t> density, const Grid& grid, CellIndex& index,
                  size_t expected) {
  index.Clear(expected);
  ForEachGridPoint(leaves, density,
                   [&](uint32_t p, uint8_t d) { index.Insert(grid.KeyOf(positions[p], d)); });
  return index.size();
}

// The cells per side whose cell count is the largest not above `count` (or the finest grid).
// Cell counts grow about as the square of cells per side on a surface: a secant step in that
// model, then bisection, until the count is within 0.2 % below the target.
double SearchCellsPerSide(std::span<const Vec3f> positions, std::span<const Leaf> leaves,
                          std::span<const uint8_t> density, const Cube& root, uint64_t count,
                          uint64_t grid_points, CellIndex& index) {
  // First guess: the leaves' squared sides estimate the area per point.
  double area = 0;
  for (size_t i = 0; i < leaves.size(); ++i) {
    if (density[i] == 0) continue;
    const double side = root.CellSide(leaves[i].key.level());
    area += side * side * density[i];
  }
  double guess = root.side * std::sqrt(double(count) / std::max(area, 1e-300));
  double below = 0, above = kMaxCellsPerSide;  // cells per side known to give <= / > count
  uint64_t below_cells = 0;
  const uint64_t tolerance = std::max<uint64_t>(1, count / 500);
  for (int pass = 0; pass < kMaxSearchPasses; ++pass) {
    guess = std::clamp(guess, 1.0, kMaxCellsPerSide);
    if (!(guess > below && guess < above)) guess = 0.5 * (below + above);
    const uint64_t cells = CountCells(positions, leaves, density, Grid(root, guess), index, count);
    if (cells <= count) {
      if (cells >= below_cells) below = guess, below_cells = cells;
      if (count - cells <= tolerance || guess >= kMaxCellsPerSide) break;
    } else {
      above = guess;
    }
    guess *= std::sqrt(double(count) / double(cells));
    if (cells >= grid_points) guess = 0.5 * (below + above);  // every point alone: halve
  }
  return below > 0 ? below : 1.0;
}

}  // namespace

std::vector<uint32_t> SelectOnGrid(std::span<const Vec3f> positions, std::span<const Leaf> leaves,
                                   std::span<const uint8_t> density, const Cube& root,
                                   uint64_t count) {
  uint64_t grid_points = 0;
  for (size_t i = 0; i < leaves.size(); ++i) grid_points += density[i] ? leaves[i].count : 0;
  std::vector<uint32_t> chosen;
  if (count >= grid_points) {
    chosen.reserve(grid_points);
    ForEachGridPoint(leaves, density, [&](uint32_t p, uint8_t) { chosen.push_back(p); });
    return chosen;
  }
  if (count == 0) return chosen;

  CellIndex index;
  const Grid grid(root,
                  SearchCellsPerSide(positions, leaves, density, root, count, grid_points, index));
  // Pass 1: cells and their points' boxes. Pass 2: the point nearest each box's centre, which
  // bounds the distance to the cell's farthest point better than the mean does.
  index.Clear(count);
  std::vector<Box3f> boxes;
  std::vector<uint32_t> members;
  ForEachGridPoint(leaves, density, [&](uint32_t p, uint8_t d) {
    const uint32_t cell = index.Insert(grid.KeyOf(positions[p], d));
    if (cell == boxes.size()) boxes.emplace_back(), members.push_back(0);
    boxes[cell].Extend(positions[p]);
    ++members[cell];
  });
  const size_t cells = boxes.size();
  std::vector<uint32_t> nearest(cells, 0);
  std::vector<float> nearest_distance(cells, std::numeric_limits<float>::infinity());
  ForEachGridPoint(leaves, density, [&](uint32_t p, uint8_t d) {
    const uint32_t cell = index.Find(grid.KeyOf(positions[p], d));
    const Vec3f centre = 0.5f * (boxes[cell].min + boxes[cell].max);
    const float distance = (positions[p] - centre).squaredNorm();
    if (distance < nearest_distance[cell]) nearest_distance[cell] = distance, nearest[cell] = p;
  });
  std::vector<Box3f>().swap(boxes);
  std::vector<float>().swap(nearest_distance);
  chosen = nearest;

  // The points the grid's rounding left over go, one at a time, to the cell with the most
  // points per kept point (ties: the first cell), each the point farthest from those it keeps.
  const uint64_t extra = count - std::min<uint64_t>(count, cells);
  if (extra > 0) {
    std::vector<uint32_t> kept(cells, 1);
    using Entry = std::pair<double, uint32_t>;  // (points per kept point after one more, -cell)
    auto priority = [&](uint32_t c) { return double(members[c]) / (kept[c] + 1); };
    auto later = [](const Entry& a, const Entry& b) {
      return a.first < b.first || (a.first == b.first && a.second > b.second);
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
    for (uint32_t c = 0; c < cells; ++c) {
      if (members[c] > 1) queue.emplace(priority(c), c);
    }
    for (uint64_t given = 0; given < extra && !queue.empty(); ++given) {
      const uint32_t c = queue.top().second;
      queue.pop();
      if (++kept[c] < members[c]) queue.emplace(priority(c), c);
    }
    // The points of cells keeping more than one, grouped by cell.
    std::vector<uint32_t> offsets(cells + 1, 0);
    for (uint32_t c = 0; c < cells; ++c)
      offsets[c + 1] = offsets[c] + (kept[c] > 1 ? members[c] : 0);
    std::vector<uint32_t> grouped(offsets[cells]);
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    ForEachGridPoint(leaves, density, [&](uint32_t p, uint8_t d) {
      const uint32_t cell = index.Find(grid.KeyOf(positions[p], d));
      if (kept[cell] > 1) grouped[fill[cell]++] = p;
    });
    std::vector<float> distance;
    for (uint32_t c = 0; c < cells; ++c) {
      if (kept[c] < 2) continue;
      const std::span<const uint32_t> points(grouped.data() + offsets[c], members[c]);
      distance.assign(points.size(), std::numeric_limits<float>::infinity());
      uint32_t last = nearest[c];
      for (uint32_t k = 1; k < kept[c]; ++k) {
        size_t best = 0;
        for (size_t j = 0; j < points.size(); ++j) {
          distance[j] =
              std::min(distance[j], (positions[points[j]] - positions[last]).squaredNorm());
          if (distance[j] > distance[best]) best = j;
        }
        last = points[best];
        distance[best] = -1;  // taken
        chosen.push_back(last);
      }
    }
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace pcm
