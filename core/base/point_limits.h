// The most points a cloud that pcm makes may hold: what an output count asked for (`pcm sample
// --points`, refine's target from --target-points, --factor × input or --rate × original) is
// checked against before any work starts, on the command line and on the wire alike.
#pragma once

#include <cstdint>

namespace pcm {

// 4 × 10^9 points, just under 2^32: a tile indexes its points with 32 bits, and whole-cloud
// refinement holds the output as one tile. Such a cloud is already 100 GB of binary PLY with
// normals and tags (25 B a point).
inline constexpr uint64_t kMaxCloudPoints = 4'000'000'000;

}  // namespace pcm
