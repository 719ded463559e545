// Exact distances from points to a triangle mesh's surface, through a bounding-volume hierarchy.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/compare/cloud_distances.h"
#include "core/geometry/point_batch.h"
#include "core/io/mesh_file.h"

namespace pcm {

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection §5.1.5,
// by Voronoi regions of the vertices and edges). A degenerate triangle (zero area) is treated as
// its three edges. Exact up to double rounding.
Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c);

// A BVH over a mesh's triangles: median splits of the triangle centroids along the longest axis,
// at most 4 triangles a leaf, nodes in one flat array. Queries return the exact nearest surface
// point: a subtree is skipped only when its box is farther than the best distance found, with
// box distances in double. Memory: about 48 bytes a triangle. Queries are thread-safe.
class TriangleBvh {
 public:
  // INVALID_ARGUMENT when the mesh has no faces, a vertex index is out of range or a vertex is not
  // finite. REQUIRES: fewer than 2^31 faces.
  static Result<TriangleBvh> Build(const TriangleMesh& mesh);

  struct Hit {
    double distance_sq = 0;
    uint32_t face = 0;  // index into the mesh's faces
    Vec3d point = Vec3d::Zero();
  };
  Hit Closest(const Vec3f& query) const;

  size_t triangle_count() const { return faces_.size(); }

 private:
  struct Node {
    Vec3f min = Vec3f::Zero(), max = Vec3f::Zero();
    uint32_t first = 0;  // leaf: first triangle; inner: first of the two adjacent children
    uint32_t count = 0;  // leaf: triangles; 0 for an inner node
  };
  struct Triangle {
    Vec3f a, b, c;
  };
  std::vector<Node> nodes_;
  std::vector<Triangle> triangles_;  // in leaf order
  std::vector<uint32_t> faces_;      // the mesh face of each entry of triangles_
};

// Distances from every point to the mesh surface: mean, RMS and max, raw and divided by
// `diagonal` (the reference cloud's), in parallel and deterministic.
struct MeshDistances {
  uint64_t triangles = 0;
  uint64_t points = 0;
  DirectedDistances raw;
  DirectedDistances normalised;
};

// REQUIRES: diagonal > 0.
MeshDistances DistancesToMesh(const TriangleBvh& bvh, std::span<const Vec3f> points,
                              double diagonal);

}  // namespace pcm
