#include "core/simplify/orientation.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numeric>

namespace pcm {
namespace {

constexpr int kBuckets = 64;
// Within a block only links this trusted (a score of 0.5 and more) join leaves into one part;
// the others are left to the second level, which weighs them against the links between blocks.
constexpr int kTrustedBucket = 47;

// Trust in orienting a leaf of normal `nb` and centroid `cb` from one of `na`, `ca`, in [-1, 1].
float LinkScore(const Vec3f& na, const Vec3f& ca, const Vec3f& nb, const Vec3f& cb) {
  const float parallel = std::abs(na.dot(nb));
  Vec3f step = cb - ca;
  const float length = step.norm();
  if (!(length > 0)) return parallel;
  step /= length;
  const float off_tangent = 0.5f * (std::abs(step.dot(na)) + std::abs(step.dot(nb)));
  return parallel - off_tangent;
}

float LinkScore(const LeafFrames& frames, uint32_t a, uint32_t b) {
  return LinkScore(frames.normals[a], frames.centroids[a], frames.normals[b], frames.centroids[b]);
}

int BucketOf(float score) {
  const int bucket = static_cast<int>((score + 1) * 0.5f * (kBuckets - 1));
  return std::clamp(bucket, 0, kBuckets - 1);
}

// A bucket queue of leaves keyed by their best link score so far (Prim's algorithm with
// quantised keys: O(1) per update, no decrease-key needed; stale entries are skipped).
class LinkQueue {
 public:
  void Push(uint32_t leaf, int bucket) {
    buckets_[bucket].push_back(leaf);
    top_ = std::max(top_, bucket);
  }
  // Returns false when empty.
  bool Pop(uint32_t& leaf, int& bucket) {
    while (top_ >= 0 && buckets_[top_].empty()) --top_;
    if (top_ < 0) return false;
    leaf = buckets_[top_].back();
    buckets_[top_].pop_back();
    bucket = top_;
    return true;
  }

 private:
  std::array<std::vector<uint32_t>, kBuckets> buckets_;
  int top_ = -1;
};

// Prim's algorithm over a graph given by `for_each_link(node, visit(next, bucket, relation))`,
// where relation (+1 / -1) is how next's orientation follows node's. Nodes are oriented
// starting from each seed of `seeds` not yet reached; `orient(seed)` gives a seed's own sign.
// Fills `sign` (0 = unreached) and, when given, `tree`: the index among the seeds that started
// a tree of the seed each node was reached from.
template <typename ForEachLink, typename SeedSign>
void Propagate(std::span<const uint32_t> seeds, ForEachLink for_each_link, SeedSign seed_sign,
               std::span<int8_t> sign, std::span<uint32_t> tree,
               std::vector<uint32_t>* tree_seeds) {
  const size_t n = sign.size();
  std::vector<int8_t> best_bucket(n, -1), relation_from_parent(n, 1);
  std::vector<uint32_t> parent(n, 0);
  LinkQueue queue;
  auto visit = [&](uint32_t node) {
    for_each_link(node, [&](uint32_t next, int bucket, int8_t relation) {
      if (sign[next] != 0 || bucket <= best_bucket[next]) return;
      best_bucket[next] = static_cast<int8_t>(bucket);
      parent[next] = node;
      relation_from_parent[next] = relation;
      queue.Push(next, bucket);
    });
  };
  for (uint32_t seed : seeds) {
    if (sign[seed] != 0) continue;
    if (!tree.empty()) tree[seed] = static_cast<uint32_t>(tree_seeds->size());
    if (tree_seeds) tree_seeds->push_back(seed);
    sign[seed] = seed_sign(seed);
    visit(seed);
    uint32_t node;
    int bucket;
    while (queue.Pop(node, bucket)) {
      if (sign[node] != 0 || bucket != best_bucket[node]) continue;  // stale entry
      sign[node] = static_cast<int8_t>(sign[parent[node]] * relation_from_parent[node]);
      if (!tree.empty()) tree[node] = tree[parent[node]];
      visit(node);
    }
  }
}

// +1 when b's normal agrees with a's as they are, else -1.
int8_t Relation(const Vec3f& na, const Vec3f& nb) { return na.dot(nb) >= 0 ? 1 : -1; }

void SplitIntoBlocks(std::span<const Leaf> leaves, std::span<const uint64_t> prefix, size_t begin,
                     size_t end, NodeKey node, uint32_t first, std::vector<uint32_t>& out) {
  if (end - begin <= 1 || prefix[end] - prefix[begin] <= kOrientationBlockPoints) {
    out.push_back(first + static_cast<uint32_t>(begin));
    return;
  }
  for (int octant = 0; octant < 8 && begin < end; ++octant) {
    const NodeKey child = node.Child(octant);
    const uint64_t child_end = child.MortonEnd();
    size_t split = begin;
    while (split < end && leaves[split].key.MortonBegin() < child_end) ++split;
    if (split > begin) SplitIntoBlocks(leaves, prefix, begin, split, child, first, out);
    begin = split;
  }
}

}  // namespace

std::vector<uint32_t> OrientationBlocks(std::span<const Leaf> leaves, NodeKey start,
                                        uint32_t first) {
  std::vector<uint64_t> prefix(leaves.size() + 1, 0);
  for (size_t i = 0; i < leaves.size(); ++i) prefix[i + 1] = prefix[i] + leaves[i].count;
  std::vector<uint32_t> begin;
  if (!leaves.empty()) SplitIntoBlocks(leaves, prefix, 0, leaves.size(), start, first, begin);
  begin.push_back(first + static_cast<uint32_t>(leaves.size()));
  return begin;
}

LeafOrienter::LeafOrienter(const LeafFrames& frames, std::vector<uint32_t> block_begin)
    : frames_(frames),
      block_begin_(std::move(block_begin)),
      sign_(block_begin_.back() - block_begin_.front(), 0),
      part_(sign_.size(), 0),
      block_parts_(blocks()),
      block_links_(blocks()) {
  assert(!block_begin_.empty());
}

void LeafOrienter::OrientBlock(uint32_t block, const AdjacencyRows& rows) {
  const uint32_t begin = BlockBegin(block), end = BlockEnd(block);
  const uint32_t size = end - begin;
  const uint32_t offset = begin - block_begin_.front();
  std::vector<uint32_t> by_height(size);
  std::iota(by_height.begin(), by_height.end(), 0u);
  std::stable_sort(by_height.begin(), by_height.end(), [&](uint32_t a, uint32_t b) {
    return frames_.top_z[begin + a] > frames_.top_z[begin + b];
  });
  std::vector<BlockLink>& links = block_links_[block];
  auto for_each_link = [&](uint32_t local, auto visit) {
    const uint32_t leaf = begin + local;
    for (uint32_t next : rows.Of(leaf)) {
      const int bucket =
          next >= begin && next < end ? BucketOf(LinkScore(frames_, leaf, next)) : -1;
      if (bucket >= kTrustedBucket) {
        visit(next - begin, bucket, Relation(frames_.normals[leaf], frames_.normals[next]));
      } else if (leaf < next) {
        links.push_back({leaf, next});  // scored in level 2, when next's normal is final too
      }
    }
  };
  auto seed_sign = [&](uint32_t local) -> int8_t {
    return frames_.normals[begin + local].z() >= 0 ? 1 : -1;
  };
  std::vector<uint32_t>& seeds = block_parts_[block];
  Propagate(by_height, for_each_link, seed_sign, std::span(sign_).subspan(offset, size),
            std::span(part_).subspan(offset, size), &seeds);
  for (uint32_t& seed : seeds) seed += begin;
}

BlockOrientation LeafOrienter::Take() && {
  BlockOrientation out;
  out.first_leaf = block_begin_.front();
  uint32_t parts = 0;
  for (uint32_t b = 0; b < blocks(); ++b) {
    for (uint32_t i = BlockBegin(b); i < BlockEnd(b); ++i) part_[i - out.first_leaf] += parts;
    parts += static_cast<uint32_t>(block_parts_[b].size());
    out.part_seed.insert(out.part_seed.end(), block_parts_[b].begin(), block_parts_[b].end());
    out.links.insert(out.links.end(), block_links_[b].begin(), block_links_[b].end());
  }
  out.sign = std::move(sign_);
  out.part = std::move(part_);
  return out;
}

PartLink ScoreLink(uint32_t a_part, const LinkEnd& a, uint32_t b_part, const LinkEnd& b) {
  return PartLink{
      a_part, b_part,
      static_cast<int8_t>(BucketOf(LinkScore(a.normal, a.centroid, b.normal, b.centroid))),
      static_cast<int8_t>(Relation(a.normal, b.normal) * a.sign * b.sign)};
}

std::vector<PartLink> StrongestLinks(std::span<const PartLink> links) {
  struct Ranked {
    uint64_t pair;
    int8_t bucket;
    uint32_t at;
  };
  std::vector<Ranked> ranked;
  ranked.reserve(links.size());
  for (uint32_t i = 0; i < links.size(); ++i) {
    const PartLink& l = links[i];
    if (l.bucket < 0) continue;
    const uint64_t pair = uint64_t{std::min(l.a, l.b)} << 32 | std::max(l.a, l.b);
    ranked.push_back({pair, l.bucket, i});
  }
  // By pair, the highest bucket first, then the first link.
  std::sort(ranked.begin(), ranked.end(), [](const Ranked& x, const Ranked& y) {
    if (x.pair != y.pair) return x.pair < y.pair;
    if (x.bucket != y.bucket) return x.bucket > y.bucket;
    return x.at < y.at;
  });
  std::vector<uint8_t> kept(links.size(), 0);
  for (size_t k = 0; k < ranked.size(); ++k) {
    if (k == 0 || ranked[k].pair != ranked[k - 1].pair) kept[ranked[k].at] = 1;
  }
  std::vector<PartLink> out;
  for (uint32_t i = 0; i < links.size(); ++i) {
    if (links[i].bucket < 0 || kept[i]) out.push_back(links[i]);
  }
  return out;
}

std::vector<int8_t> OrientParts(std::span<const float> part_top_z,
                                std::span<const PartLink> links) {
  const auto parts = static_cast<uint32_t>(part_top_z.size());
  struct Edge {
    uint32_t other;
    int8_t bucket;
    int8_t relation;
  };
  std::vector<uint32_t> offsets(parts + 1, 0);
  for (const PartLink& l : links) ++offsets[l.a + 1], ++offsets[l.b + 1];
  for (uint32_t p = 0; p < parts; ++p) offsets[p + 1] += offsets[p];
  std::vector<Edge> edges(offsets[parts]);
  std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (const PartLink& l : links) {
    edges[fill[l.a]++] = {l.b, l.bucket, l.relation};
    edges[fill[l.b]++] = {l.a, l.bucket, l.relation};
  }
  std::vector<uint32_t> seeds(parts);  // parts by their highest leaf, highest first
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](uint32_t a, uint32_t b) { return part_top_z[a] > part_top_z[b]; });
  std::vector<int8_t> flip(parts, 0);
  auto for_each_link = [&](uint32_t p, auto visit) {
    for (uint32_t k = offsets[p]; k < offsets[p + 1]; ++k) {
      visit(edges[k].other, edges[k].bucket, edges[k].relation);
    }
  };
  // A part seeding its connected set keeps its orientation: its top leaf already points to +z.
  Propagate(
      seeds, for_each_link, [](uint32_t) -> int8_t { return 1; }, flip, {}, nullptr);
  return flip;
}

}  // namespace pcm
