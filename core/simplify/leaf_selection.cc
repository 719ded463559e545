#include "core/simplify/leaf_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/geometry/box.h"

namespace pcm {
namespace {

Vec3d Signed(const Vec3d& normal, const Vec3d& towards) {
  return normal.dot(towards) >= 0 ? normal : Vec3d(-normal);
}

// Point on both planes nearest to `near`.
Vec3d CreaseLinePoint(const Vec3d& n1, const Vec3d& p1, const Vec3d& n2, const Vec3d& p2,
                      const Vec3d& near) {
  Eigen::Matrix2d a;
  a << n1.dot(n1), n1.dot(n2), n1.dot(n2), n2.dot(n2);
  const Eigen::Vector2d b(n1.dot(p1 - near), n2.dot(p2 - near));
  const Eigen::Vector2d x = a.ldlt().solve(b);
  return near + x[0] * n1 + x[1] * n2;
}

void FrameCrease(const PlaneFit& fit, LeafGeometry& g) {
  const Vec3d n1 = fit.planes[0].normal, n2 = fit.planes[1].normal;
  g.direction = n1.cross(n2).normalized();
  g.anchor = CreaseLinePoint(n1, fit.planes[0].point, n2, fit.planes[1].point, g.mean);
  const Vec3d outward = g.anchor - g.mean;
  for (int k = 0; k < 2; ++k) {
    g.plane_normals[k] = Signed(fit.planes[k].normal, outward);
    g.plane_points[k] = fit.planes[k].point;
  }
  g.plane_count = 2;
  const Vec3d sum = g.plane_normals[0] + g.plane_normals[1];
  if (sum.norm() > 1e-6) g.normal = sum.normalized();
}

bool FrameCorner(const PlaneFit& fit, LeafGeometry& g) {
  Eigen::Matrix3d normals;
  Vec3d offsets;
  for (int k = 0; k < 3; ++k) {
    normals.row(k) = fit.planes[k].normal.transpose();
    offsets[k] = fit.planes[k].normal.dot(fit.planes[k].point);
  }
  if (std::abs(normals.determinant()) < 0.05) return false;  // nearly sharing a line
  g.anchor = normals.partialPivLu().solve(offsets);
  Vec3d outward = g.anchor - g.mean;
  if (outward.norm() < 1e-12) outward = g.normal;
  Vec3d sum = Vec3d::Zero();
  for (int k = 0; k < 3; ++k) {
    g.plane_normals[k] = Signed(fit.planes[k].normal, outward);
    g.plane_points[k] = fit.planes[k].point;
    sum += g.plane_normals[k];
  }
  g.plane_count = 3;
  if (sum.norm() > 1e-6) g.normal = sum.normalized();
  return true;
}

}  // namespace

LeafGeometry MakeLeafGeometry(const LeafFeatures& features) {
  LeafGeometry g;
  g.mean = features.eigen.mean;
  g.normal = features.eigen.e0();
  g.leaf_class =
      features.leaf_class == LeafClass::kSpecial ? LeafClass::kFlat : features.leaf_class;
  if (g.leaf_class == LeafClass::kCrease && features.fit.plane_count >= 2) {
    FrameCrease(features.fit, g);
  } else if (g.leaf_class == LeafClass::kCorner && features.fit.plane_count == 3) {
    if (!FrameCorner(features.fit, g)) g.plane_count = 0;
  }
  return g;
}

bool FeatureCrossesLeaf(const LeafGeometry& g, std::span<const Vec3f> points, double cell_side) {
  if (g.plane_count < 2) return true;  // classified without planes: nothing to check against
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec3f& p : points) {
    const Vec3d d = p.cast<double>() - g.anchor;
    const double off =
        g.plane_count == 2 ? (d - d.dot(g.direction) * g.direction).norm() : d.norm();
    nearest = std::min(nearest, off);
  }
  return nearest <= 0.5 * cell_side;
}

uint32_t FlatLeafWeight(double l0, const KeepCounts& counts) {
  return l0 > counts.flat_three_above_l0 ? 3 : l0 > counts.flat_two_above_l0 ? 2 : 1;
}

namespace {

constexpr double kSharpFitShare = 1e-4;

// Appends points of the leaf by farthest-point sampling, away from the points already emitted:
// `placed` positions and the leaf's points `taken`. With none, it starts from the point nearest
// the mean. Calls emit(index) for each chosen point.
template <typename Emit>
void SpreadPoints(std::span<const Vec3f> points, std::span<const Vec3d> placed,
                  std::span<const size_t> taken, const Vec3d& mean, uint32_t count, Emit emit) {
  if (count == 0) return;
  const size_t n = points.size();
  std::vector<double> distance(n, std::numeric_limits<double>::infinity());
  auto absorb = [&](const Vec3d& q) {
    for (size_t i = 0; i < n; ++i) {
      distance[i] = std::min(distance[i], (points[i].cast<double>() - q).squaredNorm());
    }
  };
  for (const Vec3d& q : placed) absorb(q);
  for (size_t t : taken) absorb(points[t].cast<double>());
  for (size_t t : taken) distance[t] = -1;  // never chosen again
  for (uint32_t chosen = 0; chosen < count; ++chosen) {
    size_t best = 0;
    if (placed.empty() && taken.empty() && chosen == 0) {
      double nearest = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i) {
        const double d = (points[i].cast<double>() - mean).squaredNorm();
        if (d < nearest) nearest = d, best = i;
      }
    } else {
      for (size_t i = 1; i < n; ++i) {
        if (distance[i] > distance[best]) best = i;
      }
    }
    emit(best);
    absorb(points[best].cast<double>());
    distance[best] = -1;
  }
}

// The leaf's point nearest `target` that is not yet in `taken` (ties by index), added to it.
// Feature points are placed on fitted lines and apexes, which on a curved surface lie off it:
// the input point nearest the placed one keeps the compact cloud on the surface.
// REQUIRES: taken.size() < points.size().
size_t TakeNearest(std::span<const Vec3f> points, const Vec3d& target, std::vector<size_t>& taken) {
  size_t best = points.size();
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i].cast<double>() - target).squaredNorm();
    if (d < nearest && std::find(taken.begin(), taken.end(), i) == taken.end()) {
      nearest = d;
      best = i;
    }
  }
  taken.push_back(best);
  return best;
}

int NearestPlaneOf(const LeafGeometry& g, const Vec3d& p) {
  int best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < g.plane_count; ++k) {
    const double d = std::abs(g.plane_normals[k].dot(p - g.plane_points[k]));
    if (d < best_distance) best_distance = d, best = k;
  }
  return best;
}

// Whether the leaf's points lie on its fitted planes to within a small share of its size (a sharp
// crease or corner, as on a machined part): then the feature points are placed exactly on the
// fitted line or apex. On a rounded feature (a curved model) the fitted line lies off the surface,
// and the leaf's input points nearest it are kept instead.
bool FitIsSharp(std::span<const Vec3f> points, const LeafGeometry& g) {
  const double tolerance = kSharpFitShare * BoundingBox(points).Diagonal();
  for (const Vec3f& p : points) {
    const Vec3d q = p.cast<double>();
    const int k = NearestPlaneOf(g, q);
    if (!(std::abs(g.plane_normals[k].dot(q - g.plane_points[k])) <= tolerance)) return false;
  }
  return true;
}

// Crease line points: one in each of `m` equal pieces of the leaf's extent along the fitted crease
// line. On a sharp crease, the piece's middle on the line (`placed`); on a rounded one, the leaf's
// point in the piece nearest the line (`taken`; ties by index; a piece holding no point gives
// the point nearest its middle). False when the line runs beside the leaf.
bool CreaseLinePoints(std::span<const Vec3f> points, const LeafGeometry& g, uint32_t m, bool sharp,
                      std::vector<Vec3d>& placed, std::vector<size_t>& taken) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_min = kInf, t_max = -kInf, nearest = kInf;
  std::vector<double> along(points.size()), off_line(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3d d = points[i].cast<double>() - g.anchor;
    along[i] = d.dot(g.direction);
    off_line[i] = (d - along[i] * g.direction).norm();
    t_min = std::min(t_min, along[i]);
    t_max = std::max(t_max, along[i]);
    nearest = std::min(nearest, off_line[i]);
  }
  // The fitted line must run through the leaf, not beside it.
  if (!(nearest <= 0.25 * BoundingBox(points).Diagonal())) return false;
  std::vector<uint32_t> piece(points.size(), 0);
  if (t_max > t_min) {
    for (size_t i = 0; i < points.size(); ++i) {
      const double share = (along[i] - t_min) / (t_max - t_min);
      piece[i] = std::min<uint32_t>(m - 1, static_cast<uint32_t>(share * m));
    }
  }
  for (uint32_t j = 0; j < m; ++j) {
    const Vec3d middle = g.anchor + (t_min + (j + 0.5) / m * (t_max - t_min)) * g.direction;
    if (sharp) {
      placed.push_back(middle);
      continue;
    }
    // A piece's points are taken only by the fallback below for an earlier, empty piece.
    size_t best = points.size();
    for (size_t i = 0; i < points.size(); ++i) {
      if (piece[i] == j && (best == points.size() || off_line[i] < off_line[best]) &&
          std::find(taken.begin(), taken.end(), i) == taken.end()) {
        best = i;
      }
    }
    if (best == points.size()) {
      TakeNearest(points, middle, taken);
    } else {
      taken.push_back(best);
    }
  }
  return true;
}

// The three crease rays leaving a corner: a point half-way along each, inside the leaf.
void CornerRayPoints(std::span<const Vec3f> points, const LeafGeometry& g, std::vector<Vec3d>& rays,
                     std::vector<Vec3d>& ray_normals) {
  static constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& pair : kPairs) {
    const Vec3d na = g.plane_normals[pair[0]], nb = g.plane_normals[pair[1]];
    Vec3d d = na.cross(nb).normalized();
    double reach_plus = 0, reach_minus = 0;
    for (const Vec3f& p : points) {
      const Vec3d q = p.cast<double>();
      const int plane = NearestPlaneOf(g, q);
      if (plane != pair[0] && plane != pair[1]) continue;
      const double t = (q - g.anchor).dot(d);
      reach_plus = std::max(reach_plus, t);
      reach_minus = std::max(reach_minus, -t);
    }
    if (reach_minus > reach_plus) d = -d;
    const double reach = std::max(reach_plus, reach_minus);
    if (!(reach > 0)) continue;
    rays.push_back(g.anchor + 0.5 * reach * d);
    ray_normals.push_back((na + nb).normalized());
  }
}

// Thesis §4.4.5 without planes: the corner direction is the signed eigen axis with the longest
// one-sided reach; the top point is the mean of the three points furthest along it.
Vec3d ThesisCornerTop(std::span<const Vec3f> points, const Vec3d& mean, const Vec3d& normal,
                      Vec3d& direction) {
  direction = normal;
  std::vector<double> along(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    along[i] = (points[i].cast<double>() - mean).dot(direction);
  const auto [lo, hi] = std::minmax_element(along.begin(), along.end());
  if (-*lo > *hi) {
    direction = -direction;
    for (double& a : along) a = -a;
  }
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const size_t top = std::min<size_t>(3, order.size());
  std::partial_sort(order.begin(), order.begin() + top, order.end(), [&](size_t a, size_t b) {
    return along[a] > along[b] || (along[a] == along[b] && a < b);
  });
  Vec3d sum = Vec3d::Zero();
  for (size_t i = 0; i < top; ++i) sum += points[order[i]].cast<double>();
  return sum / static_cast<double>(top);
}

void Emit(PointBatch& out, const Vec3d& position, const Vec3d& normal, Feature tag, int8_t sign) {
  out.Append(position.cast<float>(), (normal * sign).cast<float>(), tag);
}

void SelectFlat(std::span<const Vec3f> points, const LeafGeometry& g, uint32_t keep, Feature tag,
                int8_t sign, PointBatch& out) {
  SpreadPoints(points, {}, {}, g.mean, keep,
               [&](size_t i) { Emit(out, points[i].cast<double>(), g.normal, tag, sign); });
}

bool Within(const Box3f& box, const Vec3d& p) {
  const Vec3d margin = Vec3d::Constant(1e-2 * box.Diagonal());
  return (p.array() >= box.min.cast<double>().array() - margin.array()).all() &&
         (p.array() <= box.max.cast<double>().array() + margin.array()).all();
}

// Feature points: on a sharp feature the fitted position itself (`placed`), else the leaf's
// point nearest it (`taken`). Emits it with `normal` and `tag`.
struct FeaturePoints {
  std::span<const Vec3f> points;
  bool sharp = false;
  std::vector<Vec3d> placed;
  std::vector<size_t> taken;

  void Add(const Vec3d& target, const Vec3d& normal, Feature tag, int8_t sign, PointBatch& out) {
    Vec3d position = target;
    // Nearly parallel planes meet far from the leaf: such an apex is not on its surface.
    if (sharp && Within(BoundingBox(points), target)) {
      placed.push_back(target);
    } else {
      position = points[TakeNearest(points, target, taken)].cast<double>();
    }
    Emit(out, position, normal, tag, sign);
  }
  size_t size() const { return placed.size() + taken.size(); }
};

void SelectCrease(std::span<const Vec3f> points, const LeafGeometry& g, uint32_t keep, int8_t sign,
                  PointBatch& out) {
  // Two thirds of the budget (rounded up) go on the line: the edge is what a crease leaf is kept
  // for, and 2 or 3 points a leaf left edges only half covered at 1 M points, 10 %.
  const uint32_t on_line = (2 * keep + 2) / 3;
  FeaturePoints line{points, g.plane_count == 2 && FitIsSharp(points, g), {}, {}};
  if (g.plane_count != 2 ||
      !CreaseLinePoints(points, g, on_line, line.sharp, line.placed, line.taken)) {
    SelectFlat(points, g, keep, Feature::kCrease, sign, out);
    return;
  }
  for (const Vec3d& p : line.placed) Emit(out, p, g.normal, Feature::kCrease, sign);
  for (size_t i : line.taken) Emit(out, points[i].cast<double>(), g.normal, Feature::kCrease, sign);
  SpreadPoints(points, line.placed, line.taken, g.mean, keep - on_line, [&](size_t i) {
    const Vec3d q = points[i].cast<double>();
    Emit(out, q, g.plane_normals[NearestPlaneOf(g, q)], Feature::kFlat, sign);
  });
}

void SelectCorner(std::span<const Vec3f> points, const LeafGeometry& g, uint32_t keep, int8_t sign,
                  PointBatch& out) {
  // The thesis's top point is a mean of input points, never on a rounded corner's surface.
  FeaturePoints chosen{points, g.plane_count == 3 && FitIsSharp(points, g), {}, {}};
  std::vector<Vec3d> rays, ray_normals;
  if (g.plane_count == 3) {
    chosen.Add(g.anchor, g.normal, Feature::kCorner, sign, out);
    CornerRayPoints(points, g, rays, ray_normals);
  } else {
    Vec3d direction;
    const Vec3d top = ThesisCornerTop(points, g.mean, g.normal, direction);
    chosen.Add(top, direction, Feature::kCorner, sign, out);
  }
  for (size_t r = 0; r < rays.size() && chosen.size() < keep; ++r) {
    chosen.Add(rays[r], ray_normals[r], Feature::kCrease, sign, out);
  }
  const uint32_t rest = keep - static_cast<uint32_t>(std::min<size_t>(chosen.size(), keep));
  SpreadPoints(points, chosen.placed, chosen.taken, g.mean, rest, [&](size_t i) {
    const Vec3d q = points[i].cast<double>();
    const Vec3d n = g.plane_count == 3 ? g.plane_normals[NearestPlaneOf(g, q)] : g.normal;
    Emit(out, q, n, g.plane_count == 3 ? Feature::kFlat : Feature::kCrease, sign);
  });
}

}  // namespace

void SelectLeafPoints(std::span<const Vec3f> points, const LeafGeometry& geometry, uint32_t keep,
                      int8_t sign, PointBatch& out) {
  if (keep == 0 || points.empty()) return;
  keep = std::min<uint32_t>(keep, static_cast<uint32_t>(points.size()));
  switch (geometry.leaf_class) {
    case LeafClass::kCrease:
      SelectCrease(points, geometry, keep, sign, out);
      break;
    case LeafClass::kCorner:
      SelectCorner(points, geometry, keep, sign, out);
      break;
    default:
      SelectFlat(points, geometry, keep, Feature::kFlat, sign, out);
      break;
  }
}

}  // namespace pcm
