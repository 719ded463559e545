#include "core/codec/direct_points.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <optional>

#include "core/codec/morton.h"
#include "core/geometry/point_batch.h"

namespace pcm::codec {

namespace {

constexpr int kRecent = 16;            // decoded points a plane is fitted to, at most
constexpr double kReachInCells = 5.0;  // how far from the cell they may lie, in cell sides

struct Plane {
  Vec3d point;
  Vec3d normal;
};

Vec3d CornerOf(uint64_t code) {
  return Vec3d(double(MortonX(code)), double(MortonY(code)), double(MortonZ(code)));
}

// The points coded last, and the plane through those near a cell.
class RecentPoints {
 public:
  void Add(uint64_t voxel) {
    points_[next_ % kRecent] = CornerOf(voxel);
    ++next_;
  }

  // The plane through the recent points within reach of the cell (side `side`, lowest corner
  // `corner`), when at least three are and they do not lie on a line.
  std::optional<Plane> PlaneNear(const Vec3d& corner, double side) const {
    const Vec3d centre = corner + Vec3d::Constant(side / 2);
    const double reach = kReachInCells * side;
    std::array<Vec3d, kRecent> near;
    int count = 0;
    for (int k = 0; k < std::min<int>(kRecent, next_); ++k) {
      if ((points_[k] - centre).cwiseAbs().maxCoeff() <= reach) near[count++] = points_[k];
    }
    if (count < 3) return std::nullopt;
    Vec3d mean = Vec3d::Zero();
    for (int k = 0; k < count; ++k) mean += near[k];
    mean /= count;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (int k = 0; k < count; ++k) {
      const Vec3d d = near[k] - mean;
      covariance += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(covariance);
    const Vec3d values = solver.eigenvalues();
    if (!(values[1] > 0.05 * values[2])) return std::nullopt;  // a line fixes no plane
    return Plane{mean, solver.eigenvectors().col(0)};
  }

 private:
  std::array<Vec3d, kRecent> points_;
  int next_ = 0;
};

// The children of the cell at `corner` with side 2 `half`, nearest the plane first (ties by
// index, so that encoder and decoder agree).
std::array<uint8_t, 8> RankChildren(const Plane& plane, const Vec3d& corner, double half) {
  std::array<double, 8> distance;
  for (int child = 0; child < 8; ++child) {
    const Vec3d centre = corner + half * Vec3d((child >> 2) & 1, (child >> 1) & 1, child & 1) +
                         Vec3d::Constant(half / 2);
    distance[child] = std::abs((centre - plane.point).dot(plane.normal));
  }
  // Insertion sort: stable, and no allocation for eight elements.
  std::array<uint8_t, 8> order = {0, 1, 2, 3, 4, 5, 6, 7};
  for (int i = 1; i < 8; ++i) {
    const uint8_t child = order[i];
    int j = i;
    for (; j > 0 && distance[order[j - 1]] > distance[child]; --j) order[j] = order[j - 1];
    order[j] = child;
  }
  return order;
}

// The rank of a child among eight, as a 3-level binary tree of models, by how many levels are
// left under the child (the plane predicts better relative to large children).
class RankModels {
 public:
  void Encode(RangeEncoder& coder, int levels_below, int rank) {
    BitModel* tree = trees_[std::min(levels_below, 3)];
    int node = 1;
    for (int b = 2; b >= 0; --b) {
      const bool bit = (rank >> b) & 1;
      coder.Encode(tree[node], bit);
      node = node * 2 + bit;
    }
  }
  int Decode(RangeDecoder& coder, int levels_below) {
    BitModel* tree = trees_[std::min(levels_below, 3)];
    int node = 1;
    for (int b = 0; b < 3; ++b) node = node * 2 + coder.Decode(tree[node]);
    return node - 8;
  }

 private:
  BitModel trees_[4][8];
};

// Walks a direct cell down to its voxel, one child a level: `choose(plane or null, corner, half,
// levels_below)` returns the child taken.
template <typename Choose>
uint64_t Descend(const DirectCell& cell, const RecentPoints& recent, Choose choose) {
  const double side = double(uint64_t{1} << cell.levels_left);
  const Vec3d cell_corner = CornerOf(cell.corner());
  const std::optional<Plane> plane = recent.PlaneNear(cell_corner, side);
  uint64_t code = cell.code;
  for (int below = cell.levels_left - 1; below >= 0; --below) {
    const Vec3d corner = CornerOf(code << (3 * (below + 1)));
    const double half = double(uint64_t{1} << below);
    code = code << 3 | choose(plane ? &*plane : nullptr, corner, half, below);
  }
  return code;
}

}  // namespace

void EncodeDirectPoints(std::span<const DirectCell> cells, std::span<const uint64_t> voxels,
                        RangeEncoder& coder) {
  RecentPoints recent;
  RankModels ranks;
  for (size_t i = 0; i < cells.size(); ++i) {
    const uint64_t voxel = voxels[i];
    Descend(cells[i], recent, [&](const Plane* plane, const Vec3d& corner, double half, int below) {
      const int child = static_cast<int>((voxel >> (3 * below)) & 7);
      if (plane == nullptr) {
        coder.EncodeBypass(child, 3);
      } else {
        const std::array<uint8_t, 8> order = RankChildren(*plane, corner, half);
        const int rank = int(std::find(order.begin(), order.end(), child) - order.begin());
        ranks.Encode(coder, below, rank);
      }
      return child;
    });
    recent.Add(voxel);
  }
}

std::vector<uint64_t> DecodeDirectPoints(std::span<const DirectCell> cells, RangeDecoder& coder) {
  RecentPoints recent;
  RankModels ranks;
  std::vector<uint64_t> voxels(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    voxels[i] = Descend(
        cells[i], recent, [&](const Plane* plane, const Vec3d& corner, double half, int below) {
          if (plane == nullptr) return static_cast<int>(coder.DecodeBypass(3));
          return static_cast<int>(RankChildren(*plane, corner, half)[ranks.Decode(coder, below)]);
        });
    recent.Add(voxels[i]);
  }
  return voxels;
}

}  // namespace pcm::codec
