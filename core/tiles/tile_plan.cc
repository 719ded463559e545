#include "core/tiles/tile_plan.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <utility>

namespace pcm {
namespace {

uint64_t CodeAtMaxDepth(uint64_t path, int level) {
  return path << (3 * (kMaxOctreeDepth - level));
}

}  // namespace

CellCounts::CellCounts(const Cube& root, int level) : root_(root), cells_of_(root, level) {
  if (level <= kDenseCountLevel) dense_.assign(size_t{1} << (3 * level), 0);
}

void CellCounts::Add(std::span<const Vec3f> points) {
  total_ += points.size();
  unfolded_ = unfolded_ || !points.empty();
  if (!dense_.empty()) {
    for (const Vec3f& p : points) ++dense_[cells_of_.PathOf(p)];
    return;
  }
  uint64_t last = ~uint64_t{0}, run = 0;  // consecutive points mostly share a coarse cell
  for (const Vec3f& p : points) {
    const uint64_t path = cells_of_.PathOf(p);
    if (path != last) {
      if (run > 0) sparse_[last] += run;
      last = path, run = 0;
    }
    ++run;
  }
  if (run > 0) sparse_[last] += run;
}

void CellCounts::Merge(const CellCounts& other) {
  assert(other.level() == level());
  unfolded_ = unfolded_ || other.total_ > 0;
  for (const auto& [path, n] : other.cells()) {
    if (dense_.empty()) {
      sparse_[path] += n;
    } else {
      dense_[path] += n;
    }
  }
  total_ += other.total_;
}

std::span<const std::pair<uint64_t, uint64_t>> CellCounts::cells() const {
  Flush();
  return cells_;
}

void CellCounts::Flush() const {
  if (!unfolded_) return;
  unfolded_ = false;
  std::vector<std::pair<uint64_t, uint64_t>> added;
  if (!dense_.empty()) {
    for (uint64_t path = 0; path < dense_.size(); ++path) {
      if (dense_[path] > 0) added.emplace_back(path, std::exchange(dense_[path], 0));
    }
  } else {
    added.assign(sparse_.begin(), sparse_.end());
    sparse_.clear();
    std::sort(added.begin(), added.end());
  }
  if (added.empty()) return;
  // Fold them in: both lists are sorted by path.
  std::vector<std::pair<uint64_t, uint64_t>> merged;
  merged.reserve(cells_.size() + added.size());
  std::merge(cells_.begin(), cells_.end(), added.begin(), added.end(), std::back_inserter(merged));
  cells_.clear();
  for (const auto& cell : merged) {
    if (!cells_.empty() && cells_.back().first == cell.first) {
      cells_.back().second += cell.second;
    } else {
      cells_.push_back(cell);
    }
  }
}

int64_t TilePlan::TileOf(const Cube& root, const Vec3f& p) const {
  return TileOfPath(LevelCells(root, count_level).PathOf(p));
}

int64_t TilePlan::TileOfPath(uint64_t path) const {
  const uint64_t code = CodeAtMaxDepth(path, count_level);
  const auto it = std::upper_bound(tiles.begin(), tiles.end(), code, [](uint64_t c, const Tile& t) {
    return c < t.key.MortonBegin();
  });
  if (it == tiles.begin()) return -1;
  const auto i = static_cast<int64_t>(it - tiles.begin()) - 1;
  return code < tiles[i].key.MortonEnd() ? i : -1;
}

TileLookup::TileLookup(const TilePlan& plan, const Cube& root)
    : plan_(plan), cells_of_(root, plan.count_level) {
  if (plan.count_level > kDenseCountLevel) return;
  table_.assign(size_t{1} << (3 * plan.count_level), -1);
  for (size_t i = 0; i < plan.tiles.size(); ++i) {
    // A tile is a node at or above the count level: a run of its cells.
    const NodeKey key = plan.tiles[i].key;
    const int shift = 3 * (plan.count_level - key.level());
    std::fill(table_.begin() + static_cast<ptrdiff_t>(key.path() << shift),
              table_.begin() + static_cast<ptrdiff_t>((key.path() + 1) << shift),
              static_cast<int32_t>(i));
  }
}

namespace {

struct Planner {
  std::span<const std::pair<uint64_t, uint64_t>> cells;
  std::vector<uint64_t> prefix;  // prefix[i] = points in cells [0, i)
  int level = 0;
  uint64_t budget = 0;
  TilePlan* plan = nullptr;

  // The cells under `node`: [first, last) of the sorted cells, given they lie in [lo, hi).
  std::pair<size_t, size_t> CellsUnder(NodeKey node, size_t lo, size_t hi) const {
    const int shift = 3 * (level - node.level());
    const uint64_t begin = node.path() << shift, end = (node.path() + 1) << shift;
    auto first = std::lower_bound(cells.begin() + lo, cells.begin() + hi, begin,
                                  [](const auto& cell, uint64_t v) { return cell.first < v; });
    auto last = std::lower_bound(first, cells.begin() + hi, end,
                                 [](const auto& cell, uint64_t v) { return cell.first < v; });
    return {static_cast<size_t>(first - cells.begin()), static_cast<size_t>(last - cells.begin())};
  }

  void Split(NodeKey node, size_t lo, size_t hi) {
    const uint64_t points = prefix[hi] - prefix[lo];
    if (points == 0) return;
    if (points <= budget || node.level() == level) {
      plan->tiles.push_back(Tile{node, points});
      plan->oversized += points > budget;
      return;
    }
    for (int octant = 0; octant < 8; ++octant) {
      const NodeKey child = node.Child(octant);
      const auto [first, last] = CellsUnder(child, lo, hi);
      Split(child, first, last);
    }
  }
};

}  // namespace

TilePlan PlanTiles(const CellCounts& counts, uint64_t budget) {
  assert(budget >= 1);
  TilePlan plan;
  plan.count_level = counts.level();
  Planner planner;
  planner.cells = counts.cells();
  planner.level = counts.level();
  planner.budget = budget;
  planner.plan = &plan;
  planner.prefix.assign(planner.cells.size() + 1, 0);
  for (size_t i = 0; i < planner.cells.size(); ++i) {
    planner.prefix[i + 1] = planner.prefix[i] + planner.cells[i].second;
  }
  planner.Split(NodeKey(), 0, planner.cells.size());
  return plan;
}

int CountLevelFor(uint64_t points, uint64_t budget) {
  // A surface occupies about 4^level cells of a level.
  const double cells =
      16.0 * static_cast<double>(points) / static_cast<double>(std::max<uint64_t>(budget, 1));
  const int level = static_cast<int>(std::ceil(std::log(std::max(cells, 1.0)) / std::log(4.0)));
  return std::clamp(level, 1, 10);
}

}  // namespace pcm
