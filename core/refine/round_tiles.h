// What a tiled refinement round (core/refine/tiled_refine.h) keeps between its passes: each
// tile's points in leaf order, its spokes' lengths and new points (in memory or in the scratch),
// and the round's leaves over all tiles, from which a tile gathers two rings of leaves around its
// own. Private to core/refine.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/tiles/cloud_tiles.h"

namespace pcm::refine_internal {

inline constexpr const char* kSortedBlob = "refine-points";
inline constexpr const char* kLengthsBlob = "refine-spokes";
inline constexpr const char* kMadeBlob = "refine-made";
// A point between passes: position, normal, feature tag.
inline constexpr size_t kRecordBytes = 2 * sizeof(Vec3f) + sizeof(Feature);
inline const Attributes kTagged{.normals = true, .features = true};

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

}  // namespace pcm::refine_internal
