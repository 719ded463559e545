// The well-known point-cloud simplifiers pcm's compact cloud is compared with (quality_bench.cc):
// PCL's VoxelGrid and UniformSampling, written here by hand as PCL computes them, and CGAL's
// grid_simplify_point_set and hierarchy_simplify_point_set, called as they are. Each is a pure
// function, positions in, positions out; RunPeerAtCount searches a peer's free parameter until
// its output has a wanted number of points.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"

namespace pcm::bench {

// PCL VoxelGrid (filters/impl/voxel_grid.hpp): the centroid of the points of every occupied cubic
// cell of side `leaf`. As in PCL the cells are those of a grid through the origin, cell
// floor(p * (1 / leaf)) per axis in float, and the bounding-box minimum only offsets the cell
// indices. Centroids are summed in double (PCL: float). Output in cell order (z, y, x major to
// minor). REQUIRES: leaf > 0 and at most 2^21 cells along any axis.
std::vector<Vec3f> VoxelGridCentroids(std::span<const Vec3f> points, float leaf);

// PCL UniformSampling (filters/impl/uniform_sampling.hpp, setRadiusSearch(leaf)): the same cells,
// and in each the input point nearest the cell's centre (the first such in input order, as PCL
// replaces its choice only by a strictly nearer point). Output in cell order. REQUIRES: as above.
std::vector<Vec3f> UniformSampling(std::span<const Vec3f> points, float leaf);

// CGAL::grid_simplify_point_set(points, epsilon): one input point of every occupied cell of a
// grid of side `epsilon` through the origin (cells floor(x / epsilon) in double). CGAL keeps the
// first point std::partition tests in each cell. REQUIRES: epsilon > 0.
std::vector<Vec3f> CgalGridSimplify(std::span<const Vec3f> points, double epsilon);

// CGAL::hierarchy_simplify_point_set with parameters size(size).maximum_variation(variation):
// clusters split through their centroid, across their largest principal axis, until each holds at
// most `size` points and its surface variation lambda_min / (l0 + l1 + l2) is at most
// `variation`; each cluster is replaced by its input point nearest its centroid. Variation 1/3
// never splits (the variation is at most 1/3). Eigen diagonalises the covariances.
// REQUIRES: points not empty, size >= 1, 0 < variation <= 1/3.
std::vector<Vec3f> CgalHierarchySimplify(std::span<const Vec3f> points, unsigned size,
                                         double variation);

enum class Peer {
  kVoxelGrid = 0,               // parameter: leaf size
  kUniformSampling = 1,         // parameter: leaf size
  kCgalGrid = 2,                // parameter: epsilon
  kCgalHierarchySize = 3,       // parameter: cluster size (whole), variation 1/3
  kCgalHierarchyVariation = 4,  // parameter: maximum variation, size = the input count
};
inline constexpr Peer kPeers[] = {Peer::kVoxelGrid, Peer::kUniformSampling, Peer::kCgalGrid,
                                  Peer::kCgalHierarchySize, Peer::kCgalHierarchyVariation};
// "voxel grid (PCL)", ..., for tables.
const char* PeerName(Peer peer);
// "leaf", "epsilon", "size", "variation".
const char* PeerParameterName(Peer peer);

// One run of `peer` with its parameter set to `parameter` (a cluster size is rounded to a whole
// number). REQUIRES: points not empty; the parameter within the peer's range.
std::vector<Vec3f> RunPeer(Peer peer, std::span<const Vec3f> points, double parameter);

struct CountSearchOptions {
  double tolerance = 0.005;  // |count - target| <= tolerance × target ends the search
  int max_runs = 30;         // runs of the peer at most
};

struct PeerRun {
  std::vector<Vec3f> points;  // of the run whose count came nearest the target
  double parameter = 0;       // that run's parameter
  int runs = 0;               // runs of the peer made by the search
  double seconds = 0;         // the whole search
  // OK when points.size() is within the tolerance of the target; otherwise OUT_OF_RANGE naming
  // the peer, the target and the nearest counts found below and above it with their parameters
  // (for a cluster size, two consecutive sizes when no whole size reaches the target).
  Status reached;
};

// Searches the parameter of `peer` for `target` output points, the output count taken as falling
// as the parameter grows: bisection in log(parameter), with secant steps on log(count) while they
// stay well inside the bracket, and steps along the count's expected slope until the target is
// bracketed. Sequential and deterministic. REQUIRES: points not empty; 1 <= target <= points.
PeerRun RunPeerAtCount(Peer peer, std::span<const Vec3f> points, size_t target,
                       const CountSearchOptions& options = {});

}  // namespace pcm::bench
