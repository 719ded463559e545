#include "core/simplify/orientation.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numeric>

namespace pcm {
namespace {

constexpr int kBuckets = 64;

// Trust in orienting `b` from `a`, in [-1, 1].
float LinkScore(const LeafFrames& frames, uint32_t a, uint32_t b) {
  const Vec3f& na = frames.normals[a];
  const Vec3f& nb = frames.normals[b];
  const float parallel = std::abs(na.dot(nb));
  Vec3f step = frames.centroids[b] - frames.centroids[a];
  const float length = step.norm();
  if (!(length > 0)) return parallel;
  step /= length;
  const float off_tangent = 0.5f * (std::abs(step.dot(na)) + std::abs(step.dot(nb)));
  return parallel - off_tangent;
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
int8_t Relation(const LeafFrames& frames, uint32_t a, uint32_t b) {
  return frames.normals[a].dot(frames.normals[b]) >= 0 ? 1 : -1;
}

}  // namespace

LeafOrienter::LeafOrienter(const LeafFrames& frames)
    : frames_(frames),
      leaves_(static_cast<uint32_t>(frames.normals.size())),
      sign_(leaves_, 0),
      part_(leaves_, 0),
      block_parts_((leaves_ + kBlockLeaves - 1) / kBlockLeaves),
      block_links_(block_parts_.size()) {}

void LeafOrienter::OrientBlock(uint32_t block, const AdjacencyRows& rows) {
  const uint32_t begin = BlockBegin(block), end = BlockEnd(block);
  assert(rows.first == begin && rows.rows() == end - begin);
  const uint32_t size = end - begin;
  std::vector<uint32_t> by_height(size);
  std::iota(by_height.begin(), by_height.end(), 0u);
  std::stable_sort(by_height.begin(), by_height.end(), [&](uint32_t a, uint32_t b) {
    return frames_.top_z[begin + a] > frames_.top_z[begin + b];
  });
  std::vector<CrossLink>& links = block_links_[block];
  auto for_each_link = [&](uint32_t local, auto visit) {
    const uint32_t leaf = begin + local;
    for (uint32_t next : rows.Of(leaf)) {
      if (next >= begin && next < end) {
        visit(next - begin, BucketOf(LinkScore(frames_, leaf, next)),
              Relation(frames_, leaf, next));
      } else if (leaf < next) {
        links.push_back({leaf, next});  // scored in Finish, when next's normal is final too
      }
    }
  };
  auto seed_sign = [&](uint32_t local) -> int8_t {
    return frames_.normals[begin + local].z() >= 0 ? 1 : -1;
  };
  Propagate(by_height, for_each_link, seed_sign, std::span(sign_).subspan(begin, size),
            std::span(part_).subspan(begin, size), &block_parts_[block]);
}

std::vector<int8_t> LeafOrienter::Finish() {
  const uint32_t blocks = this->blocks();
  std::vector<uint32_t> first_part(blocks + 1, 0);
  for (uint32_t b = 0; b < blocks; ++b) first_part[b + 1] = first_part[b] + block_parts_[b].size();
  const uint32_t parts = first_part[blocks];
  auto part_of = [&](uint32_t leaf) { return first_part[leaf / kBlockLeaves] + part_[leaf]; };
  struct PartLink {
    uint32_t other;
    int8_t bucket;
    int8_t relation;
  };
  std::vector<uint32_t> offsets(parts + 1, 0);
  for (const auto& links : block_links_) {
    for (const CrossLink& l : links) ++offsets[part_of(l.a) + 1], ++offsets[part_of(l.b) + 1];
  }
  for (uint32_t p = 0; p < parts; ++p) offsets[p + 1] += offsets[p];
  std::vector<PartLink> part_links(offsets[parts]);
  {
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (const auto& links : block_links_) {
      for (const CrossLink& l : links) {
        const auto bucket = static_cast<int8_t>(BucketOf(LinkScore(frames_, l.a, l.b)));
        const int8_t relation =
            static_cast<int8_t>(Relation(frames_, l.a, l.b) * sign_[l.a] * sign_[l.b]);
        const uint32_t pa = part_of(l.a), pb = part_of(l.b);
        part_links[fill[pa]++] = {pb, bucket, relation};
        part_links[fill[pb]++] = {pa, bucket, relation};
      }
    }
  }
  std::vector<std::vector<CrossLink>>().swap(block_links_);
  std::vector<uint32_t> seeds(parts);  // parts by their highest leaf, highest first
  std::vector<uint32_t> top_leaf(parts);
  for (uint32_t b = 0; b < blocks; ++b) {
    for (uint32_t k = 0; k < block_parts_[b].size(); ++k) {
      top_leaf[first_part[b] + k] = b * kBlockLeaves + block_parts_[b][k];
    }
  }
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::stable_sort(seeds.begin(), seeds.end(), [&](uint32_t a, uint32_t b) {
    return frames_.top_z[top_leaf[a]] > frames_.top_z[top_leaf[b]];
  });
  std::vector<int8_t> flip(parts, 0);
  auto for_each_link = [&](uint32_t p, auto visit) {
    for (uint32_t k = offsets[p]; k < offsets[p + 1]; ++k) {
      visit(part_links[k].other, part_links[k].bucket, part_links[k].relation);
    }
  };
  // A part seeding its connected set keeps its orientation: its top leaf already points to +z.
  Propagate(
      seeds, for_each_link, [](uint32_t) -> int8_t { return 1; }, flip, {}, nullptr);
  std::vector<int8_t> sign = std::move(sign_);
  for (uint32_t leaf = 0; leaf < leaves_; ++leaf) {
    sign[leaf] = static_cast<int8_t>(sign[leaf] * flip[part_of(leaf)]);
  }
  return sign;
}

}  // namespace pcm
