#include "core/tiles/outlier_fence.h"

#include <algorithm>
#include <bit>

namespace pcm {
namespace {

constexpr uint32_t kSignBit = 0x8000'0000u;
constexpr int kDroppedBits = 16;  // a bin holds the keys sharing their leading 16 bits

// Floats as unsigned integers in the same order: negative ones flipped whole, positive ones with
// the sign bit set.
uint32_t OrderedKey(float f) {
  const uint32_t bits = std::bit_cast<uint32_t>(f);
  return (bits & kSignBit) != 0 ? ~bits : bits | kSignBit;
}

float FromOrderedKey(uint32_t key) {
  return std::bit_cast<float>((key & kSignBit) != 0 ? key & ~kSignBit : ~key);
}

double BinLowest(uint32_t bin) { return FromOrderedKey(bin << kDroppedBits); }
double BinHighest(uint32_t bin) {
  return FromOrderedKey(bin << kDroppedBits | ((uint32_t{1} << kDroppedBits) - 1));
}

}  // namespace

CoordinateHistogram::CoordinateHistogram() {
  for (std::vector<uint64_t>& axis : counts_) axis.assign(kBins, 0);
}

void CoordinateHistogram::Add(std::span<const Vec3f> positions) {
  for (const Vec3f& p : positions) {
    for (int axis = 0; axis < 3; ++axis) ++counts_[axis][OrderedKey(p[axis]) >> kDroppedBits];
  }
  points_ += positions.size();
}

uint32_t CoordinateHistogram::BinOfRank(int axis, uint64_t rank) const {
  const std::vector<uint64_t>& counts = counts_[axis];
  uint64_t below = 0;
  for (uint32_t bin = 0; bin < kBins; ++bin) {
    below += counts[bin];
    if (below > rank) return bin;
  }
  return kBins - 1;  // unreachable while rank < points
}

std::optional<Fence> CoordinateHistogram::FenceOfBulk() const {
  if (points_ < kMinFencedPoints) return std::nullopt;
  const uint64_t tail = (points_ + 999) / 1000;  // ranks left out of the bulk on each side
  Vec3d lo, hi;
  for (int axis = 0; axis < 3; ++axis) {
    lo[axis] = BinLowest(BinOfRank(axis, tail));
    hi[axis] = BinHighest(BinOfRank(axis, points_ - 1 - tail));
  }
  const double reach = kFenceReach * (hi - lo).maxCoeff();
  return Fence{lo - Vec3d::Constant(reach), hi + Vec3d::Constant(reach)};
}

uint64_t RemoveOutside(const Fence& fence, PointBatch& points) {
  size_t kept = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!fence.Contains(points.positions()[i])) continue;
    if (kept != i) points.Swap(kept, i);
    ++kept;
  }
  const uint64_t removed = points.size() - kept;
  points.Resize(kept);
  return removed;
}

}  // namespace pcm
