// The octree is coded breadth first. Each level is an array of nodes in Morton order, and every
// node knows the indices of its six face neighbours at its level (or that there are none): a
// child's neighbour is a sibling, or a child of its parent's neighbour, so the next level's
// neighbours come from this level's occupancy bytes without any search.
#include "core/codec/geometry_coder.h"

#include <algorithm>
#include <array>
#include <string>

#include "core/codec/direct_points.h"
#include "core/codec/morton.h"

namespace pcm::codec {

namespace {

constexpr std::array<uint8_t, 256> MakePopcounts() {
  std::array<uint8_t, 256> counts{};
  for (int i = 0; i < 256; ++i) counts[i] = static_cast<uint8_t>((i & 1) + counts[i / 2]);
  return counts;
}
// A table, not std::popcount: without -mpopcnt that is a library call.
constexpr std::array<uint8_t, 256> kPopcount = MakePopcounts();

constexpr int kNone = -1;

struct Node {
  uint64_t code = 0;
  int32_t neighbour[6] = {kNone, kNone, kNone, kNone, kNone, kNone};  // -x +x -y +y -z +z
  uint8_t parent_children = 8;    // occupied children of its parent (8 for the root)
  bool lone_grandparent = false;  // its parent was its grandparent's only child
};

// Which face neighbours exist: bit d for neighbour[d].
uint32_t PatternOf(const Node& node) {
  uint32_t pattern = 0;
  for (int d = 0; d < 6; ++d) pattern |= uint32_t{node.neighbour[d] != kNone} << d;
  return pattern;
}

// The index of child `child` of a node whose children start at `first` (REQUIRES: occupied).
int32_t ChildIndex(uint32_t first, uint8_t occupancy, int child) {
  return static_cast<int32_t>(first + kPopcount[occupancy & ((1u << child) - 1)]);
}

// The next level: the children of `nodes` (whose occupancy bytes are `occupancy`), in Morton
// order, each with its neighbours.
void BuildChildren(const std::vector<Node>& nodes, const std::vector<uint8_t>& occupancy,
                   std::vector<uint32_t>& first_child, std::vector<Node>& next) {
  first_child.resize(nodes.size());
  uint32_t total = 0;
  for (size_t n = 0; n < nodes.size(); ++n) {
    first_child[n] = total;
    total += kPopcount[occupancy[n]];
  }
  next.resize(total);
  for (size_t n = 0; n < nodes.size(); ++n) {
    const uint8_t occ = occupancy[n];
    if (occ == 0) continue;
    const Node& parent = nodes[n];
    const uint8_t children = kPopcount[occ];
    for (int child = 0; child < 8; ++child) {
      if (!((occ >> child) & 1)) continue;
      Node& node = next[ChildIndex(first_child[n], occ, child)];
      node.code = parent.code << 3 | child;
      node.parent_children = children;
      node.lone_grandparent = parent.parent_children == 1;
      for (int d = 0; d < 6; ++d) {
        const int axis_bit = 1 << (2 - d / 2);
        const bool positive = d & 1;
        const bool high = child & axis_bit;
        const int mirror = child ^ axis_bit;
        int32_t found = kNone;
        if (positive != high) {  // the neighbour is a sibling
          if ((occ >> mirror) & 1) found = ChildIndex(first_child[n], occ, mirror);
        } else if (const int32_t q = parent.neighbour[d]; q != kNone) {
          if ((occupancy[q] >> mirror) & 1)
            found = ChildIndex(first_child[q], occupancy[q], mirror);
        }
        node.neighbour[d] = found;
      }
    }
  }
}

int Fullness(uint32_t parent_children) {
  return parent_children <= 1 ? 0 : parent_children <= 3 ? 1 : 2;
}

// The occupancy models' context, (fullness, others, adjacent, child, occupied so far), flattened.
constexpr int kSoFar = 3, kChildren = 8, kAdjacent = 8, kOthers = 4;
constexpr int kPerFullness = kOthers * kAdjacent * kChildren * kSoFar;

// The offset of (others, adjacent, child) for each neighbour pattern and child, worked out
// once: the part of the context that does not change along a node's bits.
constexpr std::array<std::array<uint16_t, 8>, 64> MakeOffsets() {
  std::array<std::array<uint16_t, 8>, 64> offsets{};
  for (uint32_t pattern = 0; pattern < 64; ++pattern) {
    for (int child = 0; child < 8; ++child) {
      const int dx = (child >> 2) & 1, dy = (child >> 1) & 1, dz = child & 1;
      const uint32_t adjacent = ((pattern >> dx) & 1) | (((pattern >> (2 + dy)) & 1) << 1) |
                                (((pattern >> (4 + dz)) & 1) << 2);
      const int others = kPopcount[pattern] - kPopcount[adjacent];
      offsets[pattern][child] = static_cast<uint16_t>(
          ((others * kAdjacent + int(adjacent)) * kChildren + child) * kSoFar);
    }
  }
  return offsets;
}
constexpr std::array<std::array<uint16_t, 8>, 64> kByPatternAndChild = MakeOffsets();

// The models of the occupancy bits: by how full the parent is, how many of the node's neighbours
// do not touch the child, which of those that do are there, the child, and how many of the
// node's children so far are occupied.
class OccupancyModels {
 public:
  // The models of one node's bits; For(child, occupied_so_far) picks one.
  class OfNode {
   public:
    BitModel& For(int child, int occupied_so_far) const {
      return models_[kByPatternAndChild[pattern_][child] + std::min(occupied_so_far, 2)];
    }

   private:
    friend class OccupancyModels;
    OfNode(BitModel* models, uint32_t pattern) : models_(models), pattern_(pattern) {}
    BitModel* models_;
    uint32_t pattern_;
  };

  OfNode ForNode(uint32_t parent_children, uint32_t pattern) {
    return OfNode(&models_[Fullness(parent_children) * kPerFullness], pattern);
  }

 private:
  BitModel models_[3 * kPerFullness];
};

// One node's occupancy byte, child by child. The last child's bit is implied when no earlier
// one is set (a node holds at least one point).
template <typename CodeBit>
uint8_t CodeOccupancy(OccupancyModels& models, const Node& node, CodeBit code_bit) {
  const OccupancyModels::OfNode node_models = models.ForNode(node.parent_children, PatternOf(node));
  uint32_t occupancy = 0;
  int occupied = 0;
  for (int child = 0; child < 8; ++child) {
    bool bit = true;
    if (child < 7 || occupied > 0) bit = code_bit(node_models.For(child, occupied), child);
    occupancy |= uint32_t{bit} << child;
    occupied += bit;
  }
  return static_cast<uint8_t>(occupancy);
}

// A node is coded directly (its one voxel's remaining bits, not its subtree) when it is its
// parent's only child and no face neighbour is occupied: an isolated point, on which an octree
// would spend a node a level for the same 3 bits a level. G-PCC calls this IDCM.
bool DirectEligible(const Node& node, int level, int depth) {
  return node.parent_children == 1 && PatternOf(node) == 0 && depth - level >= 2;
}

struct Models {
  OccupancyModels occupancy;
  BitModel is_direct[2];  // by whether the grandparent too had one child
  BitModel more_than_one[3];
  ExpGolombModel extra;
};

}  // namespace

void EncodeGeometry(std::span<const uint64_t> codes, int depth, RangeEncoder& coder) {
  std::vector<uint64_t> voxels;
  std::vector<uint32_t> voxel_counts;
  voxels.reserve(codes.size());
  for (size_t i = 0; i < codes.size(); ++i) {
    if (i == 0 || codes[i] != codes[i - 1]) {
      voxels.push_back(codes[i]);
      voxel_counts.push_back(1);
    } else {
      ++voxel_counts.back();
    }
  }
  // How full each voxel's parent was, the context of its count: 8 for direct voxels.
  std::vector<uint8_t> voxel_fullness(voxels.size(), 8);
  Models models;
  std::vector<Node> nodes(1), next;
  // The voxels under each node: [first, end) of `voxels`.
  std::vector<std::pair<uint32_t, uint32_t>> ranges{{0, uint32_t(voxels.size())}}, next_ranges;
  std::vector<uint8_t> occupancy;
  std::vector<uint32_t> first_child;
  std::vector<std::pair<DirectCell, uint32_t>> direct;  // with the index of its voxel
  for (int level = 0; level < depth && !nodes.empty(); ++level) {
    const int below = 3 * (depth - level - 1);  // bits of a voxel code under a child
    occupancy.assign(nodes.size(), 0);
    next_ranges.clear();
    for (size_t n = 0; n < nodes.size(); ++n) {
      const auto [first, end] = ranges[n];
      if (DirectEligible(nodes[n], level, depth)) {
        const bool single = end - first == 1;
        coder.Encode(models.is_direct[nodes[n].lone_grandparent], single);
        if (single) {
          direct.push_back({DirectCell{nodes[n].code, depth - level}, first});
          continue;
        }
      }
      uint32_t occ = 0;
      for (uint32_t v = first; v < end;) {
        const uint64_t child = voxels[v] >> below;
        uint32_t e = v + 1;
        while (e < end && (voxels[e] >> below) == child) ++e;
        occ |= 1u << (child & 7);
        next_ranges.push_back({v, e});
        if (level == depth - 1) voxel_fullness[v] = 0;  // set below, once the count is known
        v = e;
      }
      occupancy[n] = CodeOccupancy(models.occupancy, nodes[n], [&](BitModel& model, int child) {
        const bool bit = (occ >> child) & 1;
        coder.Encode(model, bit);
        return bit;
      });
      if (level == depth - 1) {
        for (uint32_t v = first; v < end; ++v) voxel_fullness[v] = kPopcount[occ];
      }
    }
    if (level < depth - 1) BuildChildren(nodes, occupancy, first_child, next);
    nodes.swap(next);
    ranges.swap(next_ranges);
    if (level == depth - 1) nodes.clear();
  }
  std::sort(direct.begin(), direct.end(),
            [](const auto& a, const auto& b) { return a.first.corner() < b.first.corner(); });
  std::vector<DirectCell> cells(direct.size());
  std::vector<uint64_t> direct_voxels(direct.size());
  for (size_t i = 0; i < direct.size(); ++i) {
    cells[i] = direct[i].first;
    direct_voxels[i] = voxels[direct[i].second];
  }
  EncodeDirectPoints(cells, direct_voxels, coder);
  for (size_t v = 0; v < voxels.size(); ++v) {
    coder.Encode(models.more_than_one[Fullness(voxel_fullness[v])], voxel_counts[v] > 1);
    if (voxel_counts[v] > 1) models.extra.Encode(coder, voxel_counts[v] - 2);
  }
}

Result<std::vector<uint64_t>> DecodeGeometry(RangeDecoder& coder, int depth, uint32_t point_count) {
  std::vector<Node> nodes(1), next;
  std::vector<uint8_t> occupancy;
  std::vector<uint32_t> first_child;
  // Voxels with how full their parent was (8 for direct ones), sorted at the end.
  std::vector<std::pair<uint64_t, uint8_t>> voxels;
  std::vector<DirectCell> direct;
  Models models;
  if (depth == 0) voxels.push_back({0, 8});
  for (int level = 0; level < depth && !nodes.empty(); ++level) {
    occupancy.assign(nodes.size(), 0);
    uint64_t open = 0;  // cells found at the next level, each holding a point at least
    for (size_t n = 0; n < nodes.size(); ++n) {
      const Node& node = nodes[n];
      if (DirectEligible(node, level, depth) &&
          coder.Decode(models.is_direct[node.lone_grandparent])) {
        direct.push_back({node.code, depth - level});
      } else {
        occupancy[n] = CodeOccupancy(models.occupancy, node,
                                     [&](BitModel& model, int) { return coder.Decode(model); });
        open += kPopcount[occupancy[n]];
      }
      if (voxels.size() + direct.size() + open + (nodes.size() - n - 1) > point_count) {
        return InvalidArgumentError("geometry: octree level " + std::to_string(level + 1) +
                                    " has more occupied cells than the block's " +
                                    std::to_string(point_count) + " points");
      }
    }
    if (coder.overrun()) {
      return InvalidArgumentError("geometry: the bytes end inside octree level " +
                                  std::to_string(level + 1));
    }
    if (level < depth - 1) {
      BuildChildren(nodes, occupancy, first_child, next);
      nodes.swap(next);
    } else {
      for (size_t n = 0; n < nodes.size(); ++n) {
        for (int child = 0; child < 8; ++child) {
          if ((occupancy[n] >> child) & 1) {
            voxels.push_back({nodes[n].code << 3 | child, kPopcount[occupancy[n]]});
          }
        }
      }
    }
  }
  std::sort(direct.begin(), direct.end(),
            [](const DirectCell& a, const DirectCell& b) { return a.corner() < b.corner(); });
  // Both lists are in Morton order (the last level's voxels as their parents were, the direct
  // ones as sorted): merged, not sorted again.
  const size_t octree_voxels = voxels.size();
  for (uint64_t voxel : DecodeDirectPoints(direct, coder)) voxels.push_back({voxel, 8});
  std::inplace_merge(voxels.begin(), voxels.begin() + octree_voxels, voxels.end());
  std::vector<uint64_t> codes;
  codes.reserve(point_count);
  for (size_t v = 0; v < voxels.size(); ++v) {
    uint64_t count = 1;
    if (coder.Decode(models.more_than_one[Fullness(voxels[v].second)])) {
      count = uint64_t{models.extra.Decode(coder)} + 2;
    }
    // Every voxel still to come holds at least one point.
    if (codes.size() + count + (voxels.size() - v - 1) > point_count) {
      return InvalidArgumentError("geometry: voxel " + std::to_string(v) +
                                  " holds more points than the block's " +
                                  std::to_string(point_count) + " leave room for");
    }
    codes.insert(codes.end(), count, voxels[v].first);
  }
  if (codes.size() != point_count) {
    return InvalidArgumentError("geometry: the octree holds " + std::to_string(codes.size()) +
                                " points, the block declares " + std::to_string(point_count));
  }
  if (coder.overrun()) return InvalidArgumentError("geometry: the bytes end inside the voxels");
  return codes;
}

}  // namespace pcm::codec
