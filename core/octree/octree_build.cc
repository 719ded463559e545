// Octree::Build's leaf construction. Large nodes are partitioned in place, American-flag style,
// re-quantising each point per level (no per-point memory); their children are built in
// parallel. A subtree of at most kSmallSubtree points is built by one task from the points'
// max-depth Morton codes in thread-local scratch: out-of-place counting sorts by octant, level
// by level, then one gather per attribute applies the final order.
#include "core/octree/octree_build.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <tuple>
#include <utility>

#include "core/base/prefault.h"

namespace pcm::octree_internal {
namespace {

// Nodes with more points are partitioned in place and build their children in parallel.
constexpr uint32_t kSmallSubtree = 1 << 16;

using Counts = std::array<uint32_t, 8>;

// Per-thread buffers of the small-subtree builder, reused across subtrees.
struct Scratch {
  std::vector<uint64_t> codes[2];
  std::vector<uint32_t> order[2];  // point index within the subtree
  std::vector<Vec3f> vectors;      // gather buffer
  std::vector<Feature> features;   // gather buffer
};

class Builder {
 public:
  Builder(PointBatch& points, const Cube& root, const OctreeOptions& options)
      : positions_(points.positions()),
        normals_(points.normals()),
        features_(points.features()),
        min_(root.min),
        scale_(std::ldexp(1.0 / root.side, kMaxOctreeDepth)),
        capacity_(static_cast<uint32_t>(std::max(options.leaf_capacity, 0))),
        max_depth_(options.max_depth) {
    assert(points.size() < (uint64_t{1} << 32));
    assert(max_depth_ >= 0 && max_depth_ <= kMaxOctreeDepth);
  }

  std::vector<Leaf> Run(NodeKey start) {
    std::vector<Leaf> leaves;
    const auto n = static_cast<uint32_t>(positions_.size());
    if (n > 0) BuildNode(0, n, start, nullptr, leaves);
    OrderWithinLeaves(leaves);
    return leaves;
  }

 private:
  static constexpr double kMaxCell = double{(1 << kMaxOctreeDepth) - 1};

  bool IsLeaf(uint32_t n, int level) const { return n <= capacity_ || level >= max_depth_; }

  // Cube::CellOf(p, kMaxOctreeDepth).
  Cell Quantize(const Vec3f& p) const {
    return Cell{QuantizeAxis(p.x(), min_.x(), scale_, kMaxCell),
                QuantizeAxis(p.y(), min_.y(), scale_, kMaxCell),
                QuantizeAxis(p.z(), min_.z(), scale_, kMaxCell)};
  }

  // ---- Large nodes, in place.

  // The octants of point i among the children of a node at level kMaxOctreeDepth - 1 - shift
  // (bit `shift` of its max-depth cell) and among its grandchildren (bit shift - 1, or 0).
  std::pair<int, int> Octants(uint32_t i, int shift) const {
    const Cell q = Quantize(positions_[i]);
    auto octant = [&](int bit) {
      return static_cast<int>(((q.x >> bit) & 1) << 2 | ((q.y >> bit) & 1) << 1 |
                              ((q.z >> bit) & 1));
    };
    return {octant(shift), octant(std::max(shift - 1, 0))};  // the second is unused at shift 0
  }

  void Swap(uint32_t i, uint32_t j) {
    std::swap(positions_[i], positions_[j]);
    if (!normals_.empty()) std::swap(normals_[i], normals_[j]);
    if (!features_.empty()) std::swap(features_[i], features_[j]);
  }

  // Reorders a node's points by child octant: `starts` are the children's first slots (from the
  // counts), and cycles are followed with swaps. Each point's octants are computed exactly once,
  // which also yields every child's own octant counts in `sub`.
  void Permute(const std::array<uint32_t, 9>& starts, int shift, std::array<Counts, 8>& sub) {
    // Slots [starts[o], next[o]) hold points of octant o; slots from next[o] on are untouched.
    std::array<uint32_t, 8> next;
    std::copy_n(starts.begin(), 8, next.begin());
    for (int o = 0; o < 8; ++o) {
      while (next[o] < starts[o + 1]) {
        const uint32_t i = next[o];  // the slot holding the point in hand
        auto [d, e] = Octants(i, shift);
        ++sub[d][e];
        while (d != o) {
          // Bucket d has a slot not yet holding a d point, since the one in hand is also one.
          uint32_t j;
          int dj;
          do {
            j = next[d]++;
            assert(j < starts[d + 1]);
            int ej;
            std::tie(dj, ej) = Octants(j, shift);
            ++sub[dj][ej];
          } while (dj == d);
          Swap(i, j);
          d = dj;
        }
        ++next[o];
      }
    }
  }

  // `counts`, when known, are the node's points per child octant.
  void BuildNode(uint32_t begin, uint32_t end, NodeKey key, const Counts* counts,
                 std::vector<Leaf>& out) {
    const uint32_t n = end - begin;
    const int level = key.level();
    if (IsLeaf(n, level)) {
      out.push_back(Leaf{key, begin, n});
      return;
    }
    if (n <= kSmallSubtree) {
      BuildSmall(begin, end, key, out);
      return;
    }
    const int shift = kMaxOctreeDepth - 1 - level;
    Counts count{};
    if (counts != nullptr) {
      count = *counts;
    } else {
      for (uint32_t i = begin; i < end; ++i) ++count[Octants(i, shift).first];
    }
    std::array<uint32_t, 9> starts;
    starts[0] = begin;
    for (int o = 0; o < 8; ++o) starts[o + 1] = starts[o] + count[o];
    // When all points fall in one child there is nothing to move, and that child counts its own.
    std::array<Counts, 8> sub{};
    const bool moved = std::find(count.begin(), count.end(), n) == count.end();
    if (moved) Permute(starts, shift, sub);
    // Children are disjoint ranges; each writes its own leaves, concatenated in octant order.
    std::array<std::vector<Leaf>, 8> children;
    tbb::parallel_for(0, 8, [&](int o) {
      if (starts[o] < starts[o + 1]) {
        BuildNode(starts[o], starts[o + 1], key.Child(o), moved ? &sub[o] : nullptr, children[o]);
      }
    });
    size_t total = out.size();
    for (const std::vector<Leaf>& child : children) total += child.size();
    ReserveForWriting(out, total);  // exactly: leaves are copied once per large level
    for (std::vector<Leaf>& child : children) {
      out.insert(out.end(), child.begin(), child.end());
      std::vector<Leaf>().swap(child);
    }
  }

  // ---- The canonical order within leaves.

  // Large nodes are partitioned in place by swaps, which is not stable: a point's place in its
  // leaf would depend on the points of the whole node. Sorting each leaf by finest cell, then by
  // the values' bits, makes it depend on the leaf's points alone.
  void OrderWithinLeaves(const std::vector<Leaf>& leaves) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 1024), [&](const auto& range) {
      std::vector<uint32_t> order;
      std::vector<uint64_t> codes;
      Scratch& s = scratch_.local();
      for (size_t l = range.begin(); l != range.end(); ++l) {
        const Leaf& leaf = leaves[l];
        if (leaf.count < 2) continue;
        codes.resize(leaf.count);
        order.resize(leaf.count);
        for (uint32_t k = 0; k < leaf.count; ++k) {
          const Cell q = Quantize(positions_[leaf.begin + k]);
          codes[k] = MortonSpread3(q.x) << 2 | MortonSpread3(q.y) << 1 | MortonSpread3(q.z);
          order[k] = k;
        }
        std::sort(order.begin(), order.end(),
                  [&](uint32_t a, uint32_t b) { return Before(leaf.begin, codes, a, b); });
        if (std::is_sorted(order.begin(), order.end())) continue;
        Gather(positions_.subspan(leaf.begin, leaf.count), order, s.vectors);
        if (!normals_.empty()) Gather(normals_.subspan(leaf.begin, leaf.count), order, s.vectors);
        if (!features_.empty()) {
          Gather(features_.subspan(leaf.begin, leaf.count), order, s.features);
        }
      }
    });
  }

  // Whether point a of a leaf (from `first`) comes before point b: by code, then by the bits of
  // position, normal and tag, so that only identical points tie (and then either order is the
  // same batch).
  bool Before(uint32_t first, const std::vector<uint64_t>& codes, uint32_t a, uint32_t b) const {
    if (codes[a] != codes[b]) return codes[a] < codes[b];
    auto bits = [](const Vec3f& v) {
      return std::array<uint32_t, 3>{std::bit_cast<uint32_t>(v.x()), std::bit_cast<uint32_t>(v.y()),
                                     std::bit_cast<uint32_t>(v.z())};
    };
    const auto pa = bits(positions_[first + a]), pb = bits(positions_[first + b]);
    if (pa != pb) return pa < pb;
    if (!normals_.empty()) {
      const auto na = bits(normals_[first + a]), nb = bits(normals_[first + b]);
      if (na != nb) return na < nb;
    }
    if (!features_.empty()) return features_[first + a] < features_[first + b];
    return false;
  }

  // ---- Small subtrees, from Morton codes.

  // Builds the subtree of `key` over points [begin, end).
  void BuildSmall(uint32_t begin, uint32_t end, NodeKey key, std::vector<Leaf>& out) {
    const uint32_t n = end - begin;
    Scratch& s = scratch_.local();
    for (int b = 0; b < 2; ++b) {
      ResizeForWriting(s.codes[b], std::max<size_t>(s.codes[b].size(), n));
      ResizeForWriting(s.order[b], std::max<size_t>(s.order[b].size(), n));
    }
    for (uint32_t k = 0; k < n; ++k) {
      const Cell q = Quantize(positions_[begin + k]);
      s.codes[0][k] = MortonSpread3(q.x) << 2 | MortonSpread3(q.y) << 1 | MortonSpread3(q.z);
      s.order[0][k] = k;
    }
    const size_t first_leaf = out.size();
    SmallNode(0, n, key, nullptr, 0, s, out);
    for (size_t i = first_leaf; i < out.size(); ++i) out[i].begin += begin;
    Gather(positions_.subspan(begin, n), s.order[0], s.vectors);
    if (!normals_.empty()) Gather(normals_.subspan(begin, n), s.order[0], s.vectors);
    if (!features_.empty()) Gather(features_.subspan(begin, n), s.order[0], s.features);
  }

  // Splits [begin, end) of buffer `buffer`, a node's codes; leaves get subtree-relative begins
  // and their order entries end in buffer 0.
  void SmallNode(uint32_t begin, uint32_t end, NodeKey key, const Counts* counts, int buffer,
                 Scratch& s, std::vector<Leaf>& out) {
    const uint32_t n = end - begin;
    const int level = key.level();
    if (IsLeaf(n, level)) {
      if (buffer != 0) std::copy_n(s.order[1].data() + begin, n, s.order[0].data() + begin);
      out.push_back(Leaf{key, begin, n});
      return;
    }
    const int shift = 3 * (kMaxOctreeDepth - 1 - level);
    const uint64_t* const codes = s.codes[buffer].data();
    Counts count{};
    if (counts != nullptr) {
      count = *counts;
    } else {
      for (uint32_t k = begin; k < end; ++k) ++count[(codes[k] >> shift) & 7];
    }
    const auto single = std::find(count.begin(), count.end(), n);
    if (single != count.end()) {
      SmallNode(begin, end, key.Child(static_cast<int>(single - count.begin())), nullptr, buffer, s,
                out);
      return;
    }
    std::array<uint32_t, 9> starts;
    starts[0] = begin;
    for (int o = 0; o < 8; ++o) starts[o + 1] = starts[o] + count[o];
    std::array<Counts, 8> sub{};
    Scatter(starts, shift, buffer, s, sub);
    for (int o = 0; o < 8; ++o) {
      if (starts[o] < starts[o + 1]) {
        SmallNode(starts[o], starts[o + 1], key.Child(o), &sub[o], 1 - buffer, s, out);
      }
    }
  }

  // Stable counting sort of [starts[0], starts[8]) by the octant at bit `shift` of the codes,
  // from buffer `from` into the other one; counts the children's own octants into `sub`.
  static void Scatter(const std::array<uint32_t, 9>& starts, int shift, int from, Scratch& s,
                      std::array<Counts, 8>& sub) {
    std::array<uint32_t, 8> next;
    std::copy_n(starts.begin(), 8, next.begin());
    const int sub_shift = std::max(shift - 3, 0);  // unused at shift 0: children are leaves
    const uint64_t* const codes = s.codes[from].data();
    const uint32_t* const order = s.order[from].data();
    uint64_t* const codes_out = s.codes[1 - from].data();
    uint32_t* const order_out = s.order[1 - from].data();
    for (uint32_t k = starts[0]; k < starts[8]; ++k) {
      const uint64_t code = codes[k];
      const auto o = static_cast<int>((code >> shift) & 7);
      ++sub[o][(code >> sub_shift) & 7];
      const uint32_t at = next[o]++;
      codes_out[at] = code;
      order_out[at] = order[k];
    }
  }

  // values[k] = old values[order[k]].
  template <typename T>
  static void Gather(std::span<T> values, const std::vector<uint32_t>& order,
                     std::vector<T>& buffer) {
    ResizeForWriting(buffer, std::max(buffer.size(), values.size()));
    for (size_t k = 0; k < values.size(); ++k) buffer[k] = values[order[k]];
    std::copy_n(buffer.begin(), values.size(), values.begin());
  }

  std::span<Vec3f> positions_;
  std::span<Vec3f> normals_;
  std::span<Feature> features_;
  Vec3d min_;
  double scale_;  // 2^kMaxOctreeDepth / side
  uint32_t capacity_;
  int max_depth_;
  tbb::enumerable_thread_specific<Scratch> scratch_;
};

}  // namespace

std::vector<Leaf> BuildLeaves(PointBatch& points, const Cube& root, NodeKey start,
                              const OctreeOptions& options) {
  return Builder(points, root, options).Run(start);
}

}  // namespace pcm::octree_internal
