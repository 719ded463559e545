#include "core/refine/fan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

namespace pcm {
namespace {

constexpr size_t kOrientationVoters = 8;

// Two unit vectors spanning the plane orthogonal to unit `n`.
void TangentBasis(const Vec3f& n, Vec3f& t1, Vec3f& t2) {
  const Vec3f helper = std::abs(n.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
  t1 = n.cross(helper).normalized();
  t2 = n.cross(t1);
}

}  // namespace

Fan FanBuilder::Build(uint32_t centre, std::span<const Vec3f> positions,
                      std::span<const Vec3f> normals, std::span<const Feature> features,
                      std::span<const uint32_t> candidates) {
  const Vec3f c = positions[centre];
  const Vec3f n = normals[centre];
  // The nearest candidates on any side, nearest first: insertion into a short sorted list, which
  // most candidates leave after one comparison with its last entry.
  auto closer = [](const Near& a, const Near& b) {
    return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
  };
  const size_t wanted = static_cast<size_t>(std::max(1, options_.nearest));
  near_.clear();
  for (uint32_t q : candidates) {
    const float d2 = (positions[q] - c).squaredNorm();
    if (q == centre || !(d2 > 0)) continue;
    const Near candidate{d2, q, 0, 0};
    if (near_.size() == wanted && !closer(candidate, near_.back())) continue;
    if (near_.size() < wanted) near_.push_back(candidate);
    size_t at = near_.size() - 1;
    for (; at > 0 && closer(candidate, near_[at - 1]); --at) near_[at] = near_[at - 1];
    near_[at] = candidate;
  }
  const size_t considered = near_.size();
  for (Near& k : near_) k.facing = normals[k.index].dot(n);

  // A point whose nearest neighbours nearly all face the other way is the one wrongly oriented
  // (the other side of a thin part shows as about half of them): it gets no fan.
  const size_t voters = std::min(considered, kOrientationVoters);
  size_t facing_away = 0;
  for (size_t k = 0; k < voters; ++k) facing_away += near_[k].facing < 0;
  if (voters >= 4 && facing_away * 8 >= voters * 7) return Fan{};

  // Spokes longer than a few times the distance to the nearest point (on either side, so that a
  // point without neighbours of its own orientation gets none) would bridge a hole or a gap.
  kept_.clear();
  const float max_distance2 =
      considered > 0
          ? near_[0].distance2 * float(options_.max_spoke_ratio * options_.max_spoke_ratio)
          : 0;
  const bool flat_centre = features[centre] == Feature::kFlat;
  for (size_t k = 0; k < considered; ++k) {
    const Near& candidate = near_[k];
    if (candidate.distance2 > max_distance2) break;
    const bool flat_pair = flat_centre && features[candidate.index] == Feature::kFlat;
    const double min_dot = flat_pair ? options_.min_flat_normal_dot : options_.min_normal_dot;
    if (!(candidate.facing > min_dot)) continue;
    const Vec3f q = positions[candidate.index];
    bool shadowed = false;
    for (const Near& r : kept_) {
      const Vec3f rc = c - positions[r.index], rq = q - positions[r.index];
      // cos(angle c r q) < -0.4: the angle exceeds 114° (the second ring of a regular lattice
      // sits at exactly 120°).
      const float dot = rc.dot(rq);
      if (dot < 0 && dot * dot > 0.16f * rc.squaredNorm() * rq.squaredNorm()) {
        shadowed = true;
        break;
      }
    }
    if (!shadowed) kept_.push_back(candidate);
  }

  Vec3f t1, t2;
  TangentBasis(n, t1, t2);
  for (Near& k : kept_) {
    const Vec3f d = positions[k.index] - c;
    k.angle = std::atan2(d.dot(t2), d.dot(t1));
  }
  std::sort(kept_.begin(), kept_.end(), [](const Near& a, const Near& b) {
    return a.angle < b.angle || (a.angle == b.angle && a.index < b.index);
  });
  constexpr double kFullTurn = 2 * std::numbers::pi;
  auto gap = [&](size_t i) {
    const size_t next = (i + 1) % kept_.size();
    const double g = kept_[next].angle - kept_[i].angle;
    return next == 0 ? g + kFullTurn : g;
  };
  // Drop the farther of two ring points closer in angle than the minimum, then the farthest
  // while the ring is too large.
  const double min_gap = options_.min_angle_deg * std::numbers::pi / 180;
  for (bool changed = true; changed && kept_.size() > 1;) {
    changed = false;
    for (size_t i = 0; i < kept_.size() && kept_.size() > 1; ++i) {
      if (gap(i) >= min_gap) continue;
      const size_t next = (i + 1) % kept_.size();
      kept_.erase(kept_.begin() +
                  static_cast<std::ptrdiff_t>(closer(kept_[i], kept_[next]) ? next : i));
      changed = true;
    }
  }
  while (kept_.size() > kMaxFanSize) {
    kept_.erase(std::max_element(kept_.begin(), kept_.end(), closer));
  }

  Fan fan;
  fan.size = static_cast<uint8_t>(kept_.size());
  const double open_gap = options_.open_gap_deg * std::numbers::pi / 180;
  for (size_t i = 0; i < kept_.size(); ++i) {
    fan.ring[i] = kept_[i].index;
    if (kept_.size() < 3 || gap(i) > open_gap) fan.open |= static_cast<uint8_t>(1u << i);
  }
  return fan;
}

}  // namespace pcm
