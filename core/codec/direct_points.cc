#include "core/codec/direct_points.h"

#include <algorithm>
#include <array>
#include <optional>

#include "core/codec/lattice_plane.h"
#include "core/codec/morton.h"

namespace pcm::codec {

namespace {

constexpr int kRecent = 16;           // decoded points a plane is fitted to, at most
constexpr int64_t kReachInCells = 5;  // how far from the cell they may lie, in cell sides

GridPoint CornerOf(uint64_t code) {
  return {int64_t{MortonX(code)}, int64_t{MortonY(code)}, int64_t{MortonZ(code)}};
}

// The points coded last, and the plane through those near a cell.
class RecentPoints {
 public:
  void Add(uint64_t voxel) {
    points_[next_ % kRecent] = CornerOf(voxel);
    ++next_;
  }

  // The plane through the recent points within reach of the cell (side `side`, lowest corner
  // `corner`: every coordinate within kReachInCells sides of its centre), when at least three
  // are.
  std::optional<LatticePlane> PlaneNear(const GridPoint& corner, int64_t side) const {
    std::array<GridPoint, kRecent> near;
    size_t count = 0;
    for (int k = 0; k < std::min(kRecent, next_); ++k) {
      bool within = true;
      for (int a = 0; a < 3; ++a) {
        const int64_t twice_offset = 2 * points_[k][a] - (2 * corner[a] + side);
        within = within && std::abs(twice_offset) <= 2 * kReachInCells * side;
      }
      if (within) near[count++] = points_[k];
    }
    if (count < 3) return std::nullopt;
    return FitLatticePlane(std::span(near).first(count));
  }

 private:
  std::array<GridPoint, kRecent> points_;
  int next_ = 0;
};

// The children of the cell at `corner` whose children have side `half`, nearest the plane first
// (ties by index), by exact integer distances.
std::array<uint8_t, 8> RankChildren(const LatticePlane& plane, const GridPoint& corner,
                                    int64_t half) {
  // The distance is linear in the child's offsets: that of the lowest child's centre, plus
  // 2 × half × count × normal_a for each axis the child is offset along.
  GridPoint twice_lowest_centre;
  int64_t along[3];
  for (int a = 0; a < 3; ++a) {
    twice_lowest_centre[a] = 2 * corner[a] + half;
    along[a] = 2 * half * plane.count * plane.normal[a];
  }
  const int64_t lowest = plane.ScaledDistance(twice_lowest_centre);
  // Each child's distance with its index in the low bits, so that ties go by index; sorted by a
  // 19-comparator network (branch-free, where an insertion sort mispredicts).
  std::array<uint64_t, 8> keys;
  for (int child = 0; child < 8; ++child) {
    const int64_t distance = std::abs(lowest + ((child >> 2) & 1) * along[0] +
                                      ((child >> 1) & 1) * along[1] + (child & 1) * along[2]);
    keys[child] = static_cast<uint64_t>(distance) << 3 | static_cast<uint64_t>(child);
  }
  static constexpr uint8_t kNetwork[19][2] = {
      {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}, {0, 1}, {2, 3},
      {4, 5}, {6, 7}, {2, 4}, {3, 5}, {1, 4}, {3, 6}, {1, 2}, {3, 4}, {5, 6}};
  for (const auto& [i, j] : kNetwork) {
    const uint64_t low = std::min(keys[i], keys[j]), high = std::max(keys[i], keys[j]);
    keys[i] = low;
    keys[j] = high;
  }
  std::array<uint8_t, 8> order;
  for (int rank = 0; rank < 8; ++rank) order[rank] = static_cast<uint8_t>(keys[rank] & 7);
  return order;
}

// The rank of a child among eight, as a 3-level binary tree of models, by how many levels are
// left under the child (the plane predicts better relative to large children).
class RankModels {
 public:
  void Encode(RangeEncoder& coder, int levels_below, int rank) {
    BitModel* tree = trees_[std::min(levels_below, 3)];
    int node = 1;
    for (int b = 2; b >= 0; --b) {
      const bool bit = (rank >> b) & 1;
      coder.Encode(tree[node], bit);
      node = node * 2 + bit;
    }
  }
  int Decode(RangeDecoder& coder, int levels_below) {
    BitModel* tree = trees_[std::min(levels_below, 3)];
    int node = 1;
    for (int b = 0; b < 3; ++b) node = node * 2 + coder.Decode(tree[node]);
    return node - 8;
  }

 private:
  BitModel trees_[4][8];
};

// Walks a direct cell down to its voxel, one child a level: `choose(plane or null, corner, half,
// levels_below)` returns the child taken.
template <typename Choose>
uint64_t Descend(const DirectCell& cell, const RecentPoints& recent, Choose choose) {
  const int64_t side = int64_t{1} << cell.levels_left;
  GridPoint corner = CornerOf(cell.corner());
  const std::optional<LatticePlane> plane = recent.PlaneNear(corner, side);
  uint64_t code = cell.code;
  for (int below = cell.levels_left - 1; below >= 0; --below) {
    const int64_t half = int64_t{1} << below;
    const int child = choose(plane ? &*plane : nullptr, corner, half, below);
    for (int a = 0; a < 3; ++a) corner[a] += ((child >> (2 - a)) & 1) * half;
    code = code << 3 | static_cast<uint64_t>(child);
  }
  return code;
}

}  // namespace

void EncodeDirectPoints(std::span<const DirectCell> cells, std::span<const uint64_t> voxels,
                        RangeEncoder& coder) {
  RecentPoints recent;
  RankModels ranks;
  for (size_t i = 0; i < cells.size(); ++i) {
    const uint64_t voxel = voxels[i];
    Descend(cells[i], recent,
            [&](const LatticePlane* plane, const GridPoint& corner, int64_t half, int below) {
              const int child = static_cast<int>((voxel >> (3 * below)) & 7);
              if (plane == nullptr) {
                coder.EncodeBypass(child, 3);
              } else {
                const std::array<uint8_t, 8> order = RankChildren(*plane, corner, half);
                const int rank = int(std::find(order.begin(), order.end(), child) - order.begin());
                ranks.Encode(coder, below, rank);
              }
              return child;
            });
    recent.Add(voxel);
  }
}

std::vector<uint64_t> DecodeDirectPoints(std::span<const DirectCell> cells, RangeDecoder& coder) {
  RecentPoints recent;
  RankModels ranks;
  std::vector<uint64_t> voxels(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    voxels[i] = Descend(
        cells[i], recent,
        [&](const LatticePlane* plane, const GridPoint& corner, int64_t half, int below) {
          if (plane == nullptr) return static_cast<int>(coder.DecodeBypass(3));
          return static_cast<int>(RankChildren(*plane, corner, half)[ranks.Decode(coder, below)]);
        });
    recent.Add(voxels[i]);
  }
  return voxels;
}

}  // namespace pcm::codec
