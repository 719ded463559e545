#include "core/simplify/orientation.h"

#include <algorithm>
#include <array>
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

}  // namespace

std::vector<int8_t> OrientLeaves(const LeafFrames& frames, const Octree& octree) {
  const uint32_t n = static_cast<uint32_t>(frames.normals.size());
  std::vector<int8_t> sign(n, 0);  // 0 = not yet oriented
  std::vector<int8_t> best_bucket(n, -1);
  std::vector<uint32_t> parent(n, 0);
  std::vector<uint32_t> by_height(n);
  std::iota(by_height.begin(), by_height.end(), 0u);
  std::stable_sort(by_height.begin(), by_height.end(),
                   [&](uint32_t a, uint32_t b) { return frames.top_z[a] > frames.top_z[b]; });
  LinkQueue queue;
  std::vector<uint32_t> adjacent;
  auto visit = [&](uint32_t leaf) {
    octree.Adjacent(leaf, adjacent);
    for (uint32_t next : adjacent) {
      if (sign[next] != 0) continue;
      const int bucket = BucketOf(LinkScore(frames, leaf, next));
      if (bucket > best_bucket[next]) {
        best_bucket[next] = static_cast<int8_t>(bucket);
        parent[next] = leaf;
        queue.Push(next, bucket);
      }
    }
  };
  for (uint32_t seed : by_height) {
    if (sign[seed] != 0) continue;
    sign[seed] = frames.normals[seed].z() >= 0 ? 1 : -1;
    visit(seed);
    uint32_t leaf;
    int bucket;
    while (queue.Pop(leaf, bucket)) {
      if (sign[leaf] != 0 || bucket != best_bucket[leaf]) continue;  // stale entry
      const uint32_t from = parent[leaf];
      const float agree = frames.normals[from].dot(frames.normals[leaf]) * sign[from];
      sign[leaf] = agree >= 0 ? 1 : -1;
      visit(leaf);
    }
  }
  return sign;
}

}  // namespace pcm
