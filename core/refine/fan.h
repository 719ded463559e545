// A point's virtual triangle fan (docs/algorithms.md §4): the one-ring a mesh would give it, found
// among nearby points. Loop's rules then apply to the fan's spokes as to a mesh's edges.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm {

inline constexpr int kMaxFanSize = 8;

struct Fan {
  // Ring points (indices into the cloud), by angle around the centre's normal.
  std::array<uint32_t, kMaxFanSize> ring{};
  uint8_t size = 0;
  // Bit i set: the angular gap from ring[i] to ring[i + 1 mod size] is open (no triangle),
  // because it spans more than 160° (docs/algorithms.md §4) or the ring has fewer than 3 points.
  uint8_t open = 0;

  bool GapOpen(int i) const { return (open >> i) & 1; }
  // The position of `point` in the ring, or -1.
  int Find(uint32_t point) const {
    for (int i = 0; i < size; ++i) {
      if (ring[i] == point) return i;
    }
    return -1;
  }
};

struct FanOptions {
  int nearest = 12;           // candidates considered: the nearest same-side points
  double min_angle_deg = 10;  // ring points closer in angle than this: the farther one goes
  double open_gap_deg = 160;  // wider angular gaps hold no triangle
  // Candidates whose normal is further off are another face: 60° for spokes with a crease or
  // corner end (a crease point's normal bisects its faces'), 37° between flat points, so that no
  // spoke between two flat points cuts across a crease.
  double min_normal_dot = 0.5;
  double min_flat_normal_dot = 0.8;
  // Ring points farther than this times the nearest point (either side) would bridge a gap.
  double max_spoke_ratio = 3;
};

// Builds fans, reusing its buffers between calls (one builder a thread).
class FanBuilder {
 public:
  explicit FanBuilder(const FanOptions& options = {}) : options_(options) {}

  // The fan of point `centre` (an index into `positions` / `normals`, unit normals) among
  // `candidates` (indices; may include the centre). Ring points are the nearest same-side
  // candidates that no nearer kept candidate shadows: q is dropped when a kept r sees c and q at
  // an angle above 114° (r lies near the segment c q), which leaves about the Delaunay one-ring.
  // A centre whose nearest points nearly all face the other way is wrongly oriented and gets an
  // empty fan. Deterministic: ties go to the smaller index.
  Fan Build(uint32_t centre, std::span<const Vec3f> positions, std::span<const Vec3f> normals,
            std::span<const Feature> features, std::span<const uint32_t> candidates);

  struct Near {
    float distance2;
    uint32_t index;
    float angle = 0;
    float facing = 0;  // the dot product of its normal with the centre's
  };
  // The last Build's nearest candidates (FanOptions::nearest of them, either side), nearest
  // first; valid until the next Build.
  std::span<const Near> nearest() const { return near_; }

 private:
  FanOptions options_;
  std::vector<Near> near_;
  std::vector<Near> kept_;
};

}  // namespace pcm
