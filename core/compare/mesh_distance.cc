#include "core/compare/mesh_distance.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Geometry>

#include "core/compare/parallel.h"

namespace pcm {
namespace {

constexpr uint32_t kLeafTriangles = 4;
constexpr int kStackDepth = 128;  // median splits: depth ≤ log2(2^31 / 4) + 1 ≪ 128

Vec3d ClosestOnSegment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len_sq = ab.squaredNorm();
  if (len_sq == 0) return a;
  const double t = std::clamp((p - a).dot(ab) / len_sq, 0.0, 1.0);
  return a + t * ab;
}

// Squared distance from p to the box [min, max], in double.
double BoxDistanceSq(const Vec3f& min, const Vec3f& max, const Vec3d& p) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double lo = min[k], hi = max[k];
    const double e = p[k] < lo ? lo - p[k] : (p[k] > hi ? p[k] - hi : 0.0);
    d += e * e;
  }
  return d;
}

}  // namespace

Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d ab = b - a, ac = c - a;
  if (ab.cross(ac).squaredNorm() <= 1e-28 * ab.squaredNorm() * ac.squaredNorm()) {
    // Zero area: the nearest of the three edges (some of which may be points).
    Vec3d best = ClosestOnSegment(p, a, b);
    for (const Vec3d& q : {ClosestOnSegment(p, b, c), ClosestOnSegment(p, c, a)}) {
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  const Vec3d ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

Result<TriangleBvh> TriangleBvh::Build(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) return InvalidArgumentError("the mesh has no faces");
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      return InvalidArgumentError("mesh vertex " + std::to_string(v) + " is not finite");
    }
  }
  const size_t n = mesh.faces.size();
  for (size_t f = 0; f < n; ++f) {
    for (uint32_t v : mesh.faces[f]) {
      if (v >= mesh.vertices.size()) {
        return InvalidArgumentError("mesh face " + std::to_string(f) + " uses vertex " +
                                    std::to_string(v) + " but the mesh has " +
                                    std::to_string(mesh.vertices.size()) + " vertices");
      }
    }
  }
  std::vector<Vec3f> centroids(n);
  for (size_t f = 0; f < n; ++f) {
    const auto& [i, j, k] = mesh.faces[f];
    centroids[f] = (mesh.vertices[i] + mesh.vertices[j] + mesh.vertices[k]) / 3.0f;
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);

  TriangleBvh bvh;
  bvh.nodes_.reserve(2 * (n / kLeafTriangles + 1));
  struct Pending {
    uint32_t node, begin, end;
  };
  std::vector<Pending> pending{{0, 0, static_cast<uint32_t>(n)}};
  bvh.nodes_.push_back({});
  while (!pending.empty()) {
    const Pending item = pending.back();
    pending.pop_back();
    Vec3f min = Vec3f::Constant(std::numeric_limits<float>::infinity()), max = -min;
    Vec3f cmin = min, cmax = max;
    for (uint32_t t = item.begin; t < item.end; ++t) {
      for (uint32_t v : mesh.faces[order[t]]) {
        min = min.cwiseMin(mesh.vertices[v]);
        max = max.cwiseMax(mesh.vertices[v]);
      }
      cmin = cmin.cwiseMin(centroids[order[t]]);
      cmax = cmax.cwiseMax(centroids[order[t]]);
    }
    Node& node = bvh.nodes_[item.node];
    node.min = min;
    node.max = max;
    if (item.end - item.begin <= kLeafTriangles) {
      node.first = item.begin;
      node.count = item.end - item.begin;
      continue;
    }
    int axis = 0;
    (cmax - cmin).maxCoeff(&axis);
    const uint32_t mid = item.begin + (item.end - item.begin) / 2;
    std::nth_element(order.begin() + item.begin, order.begin() + mid, order.begin() + item.end,
                     [&](uint32_t a, uint32_t b) {
                       return centroids[a][axis] != centroids[b][axis]
                                  ? centroids[a][axis] < centroids[b][axis]
                                  : a < b;
                     });
    const uint32_t children = static_cast<uint32_t>(bvh.nodes_.size());
    node.first = children;
    node.count = 0;
    bvh.nodes_.push_back({});  // invalidates `node`
    bvh.nodes_.push_back({});
    pending.push_back({children + 1, mid, item.end});
    pending.push_back({children, item.begin, mid});
  }
  bvh.triangles_.resize(n);
  bvh.faces_ = std::move(order);
  for (size_t t = 0; t < n; ++t) {
    const auto& [i, j, k] = mesh.faces[bvh.faces_[t]];
    bvh.triangles_[t] = {mesh.vertices[i], mesh.vertices[j], mesh.vertices[k]};
  }
  return bvh;
}

TriangleBvh::Hit TriangleBvh::Closest(const Vec3f& query) const {
  const Vec3d p = query.cast<double>();
  Hit best;
  best.distance_sq = std::numeric_limits<double>::infinity();
  struct Entry {
    uint32_t node;
    double distance_sq;
  };
  Entry stack[kStackDepth];
  int top = 0;
  stack[top++] = {0, BoxDistanceSq(nodes_[0].min, nodes_[0].max, p)};
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.distance_sq >= best.distance_sq) continue;
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (uint32_t t = node.first; t < node.first + node.count; ++t) {
        const Triangle& tri = triangles_[t];
        const Vec3d q = ClosestPointOnTriangle(p, tri.a.cast<double>(), tri.b.cast<double>(),
                                               tri.c.cast<double>());
        const double d = (q - p).squaredNorm();
        if (d < best.distance_sq) best = {d, faces_[t], q};
      }
      continue;
    }
    Entry near{node.first, BoxDistanceSq(nodes_[node.first].min, nodes_[node.first].max, p)};
    Entry far{node.first + 1,
              BoxDistanceSq(nodes_[node.first + 1].min, nodes_[node.first + 1].max, p)};
    if (far.distance_sq < near.distance_sq) std::swap(near, far);
    assert(top + 2 <= kStackDepth);
    if (far.distance_sq < best.distance_sq) stack[top++] = far;
    if (near.distance_sq < best.distance_sq) stack[top++] = near;
  }
  return best;
}

MeshDistances DistancesToMesh(const TriangleBvh& bvh, std::span<const Vec3f> points,
                              double diagonal) {
  assert(diagonal > 0);
  std::vector<double> distance_sq(points.size());
  const std::vector<uint32_t> order = compare_internal::SpatialOrder(points);
  compare_internal::ForEachIndexIn(
      order, 512, [&](size_t i) { distance_sq[i] = bvh.Closest(points[i]).distance_sq; });
  MeshDistances out;
  out.triangles = bvh.triangle_count();
  out.points = points.size();
  out.raw = SummariseSquared(distance_sq);
  out.normalised = {out.raw.mean / diagonal, out.raw.rms / diagonal, out.raw.max / diagonal};
  return out;
}

}  // namespace pcm
