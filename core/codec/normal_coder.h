// The normals of a .pcmz block, within a tolerance the header states: most are not sent but
// derived by the decoder from what it already has (docs/pcmz-format.md, "Normals"). Point by
// point, in the block's order, one of three modes is coded:
//   repeat    the previous point's decoded normal (points kept from one octree leaf share it);
//   fit       the normal of the lattice plane through the nearest decoded points around it in
//             the block's order, turned to the previous decoded normal's side, and a flip bit;
//   explicit  the normal's octahedral cell (core/codec/octahedral.h), as a difference from the
//             previous decoded normal's.
// The encoder takes the first mode whose normal lies within the tolerance of the true one, so
// every decoded normal does, and has the true one's orientation.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/codec/lattice_plane.h"
#include "core/codec/range_coder.h"
#include "core/geometry/point_batch.h"

namespace pcm::codec {

struct NormalCoding {
  double tolerance_degrees = 10;  // the largest angle between a decoded normal and the true one
  int bits = 8;                   // octahedral cell bits an axis of explicit normals (4..16)
};

// The octahedral bits an axis that keep explicit normals well within `tolerance_degrees`
// (quantisation below half the tolerance).
int OctBitsFor(double tolerance_degrees);

// Codes unit `normals` of the points at grid `cells` (block-local, in the block's order), with
// their `features` as context (empty when the block has none). Returns the decoded normals, which
// the decoder will reproduce exactly. REQUIRES: sizes match, normals unit and finite.
std::vector<Vec3f> EncodeNormals(std::span<const GridPoint> cells,
                                 std::span<const Feature> features, std::span<const Vec3f> normals,
                                 const NormalCoding& coding, RangeEncoder& coder);

// Decodes the normals EncodeNormals wrote for these cells and features.
std::vector<Vec3f> DecodeNormals(std::span<const GridPoint> cells,
                                 std::span<const Feature> features, const NormalCoding& coding,
                                 RangeDecoder& coder);

}  // namespace pcm::codec
