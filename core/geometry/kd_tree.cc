#include "core/geometry/kd_tree.h"

#include <cassert>
#include <cmath>

#include <nanoflann.hpp>

namespace pcm {
namespace {

struct SpanAdaptor {
  std::span<const Vec3f> points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return points[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, SpanAdaptor>,
                                                 SpanAdaptor, 3, uint32_t>;

}  // namespace

struct PointKdTree::Index {
  explicit Index(std::span<const Vec3f> points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  SpanAdaptor adaptor;
  Tree tree;
};

PointKdTree::PointKdTree(std::span<const Vec3f> points)
    : points_(points), index_(std::make_unique<Index>(points)) {}
PointKdTree::~PointKdTree() = default;
PointKdTree::PointKdTree(PointKdTree&&) noexcept = default;
PointKdTree& PointKdTree::operator=(PointKdTree&&) noexcept = default;

Neighbour PointKdTree::Nearest(const Vec3f& query) const {
  assert(!points_.empty());
  uint32_t index = 0;
  float distance_sq = 0;
  index_->tree.knnSearch(query.data(), 1, &index, &distance_sq);
  return {index, std::sqrt(distance_sq)};
}

std::vector<Neighbour> PointKdTree::Nearest(const Vec3f& query, size_t k) const {
  std::vector<uint32_t> indices(k);
  std::vector<float> distances_sq(k);
  const size_t found = index_->tree.knnSearch(query.data(), k, indices.data(), distances_sq.data());
  std::vector<Neighbour> out(found);
  for (size_t i = 0; i < found; ++i) out[i] = {indices[i], std::sqrt(distances_sq[i])};
  return out;
}

}  // namespace pcm
