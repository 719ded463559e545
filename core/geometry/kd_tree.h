// Nearest-neighbour queries over a span of points: a nanoflann k-d tree read through a zero-copy
// adaptor. REQUIRES: the points outlive the tree and do not change. Queries are thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm {

struct Neighbour {
  uint32_t index = 0;
  float distance = 0;  // Euclidean, not squared
};

class PointKdTree {
 public:
  explicit PointKdTree(std::span<const Vec3f> points);
  ~PointKdTree();
  PointKdTree(PointKdTree&&) noexcept;
  PointKdTree& operator=(PointKdTree&&) noexcept;

  size_t size() const { return points_.size(); }
  // REQUIRES: size() > 0.
  Neighbour Nearest(const Vec3f& query) const;
  // Up to k nearest, nearest first.
  std::vector<Neighbour> Nearest(const Vec3f& query, size_t k) const;

 private:
  struct Index;
  std::span<const Vec3f> points_;
  std::unique_ptr<Index> index_;
};

}  // namespace pcm
