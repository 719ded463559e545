#include "core/render/splat.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/geometry/box.h"

namespace pcm {

namespace {

constexpr int kFinestResolution = 128;
constexpr int kCoarsestResolution = 4;
// The average point should see at least this many points in its 27 voxels (about h >= 1.5 ×
// spacing on a plane), so that the square root below is not dominated by counting noise.
constexpr double kMinMeanNeighbours = 20;
// Mean area of a plane through the middle of a 3h cube, in (3h)²: 1 for an axis-aligned plane,
// 1.30 and 1.41 for the two diagonal ones.
constexpr float kBlockArea = 1.2f;
constexpr uint32_t kNoCell = UINT32_MAX;
constexpr size_t kGrain = 16 * 1024;  // points a parallel task

// Point counts on a voxel grid, summed over the 3 × 3 × 3 voxels around each voxel.
class VoxelCounts {
 public:
  VoxelCounts(const Box3f& box, float voxel, std::span<const Vec3f> positions)
      : min_(box.min), inverse_voxel_(1 / voxel), cells_(positions.size()) {
    const Vec3f extent = box.Extent();
    for (int a = 0; a < 3; ++a) {
      dims_[a] = std::clamp(int(extent[a] * inverse_voxel_) + 1, 1, kFinestResolution + 1);
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size(), kGrain), [&](auto range) {
      for (size_t i = range.begin(); i < range.end(); ++i) {
        cells_[i] = positions[i].allFinite() ? Cell(positions[i]) : kNoCell;
      }
    });
    counts_.assign(size_t(dims_[0]) * dims_[1] * dims_[2], 0);
    for (uint32_t cell : cells_) {
      if (cell != kNoCell) ++counts_[cell];
    }
    std::vector<uint32_t> scratch(counts_.size());
    for (int axis = 0; axis < 3; ++axis) BoxSum(axis, scratch);
  }

  // The number of points in the 27 voxels around point i's voxel; 0 for a non-finite point.
  uint32_t Neighbours(size_t i) const { return cells_[i] == kNoCell ? 0 : counts_[cells_[i]]; }

 private:
  uint32_t Cell(const Vec3f& p) const {
    uint32_t index = 0;
    for (int a = 2; a >= 0; --a) {
      const int c = std::clamp(int((p[a] - min_[a]) * inverse_voxel_), 0, dims_[a] - 1);
      index = index * uint32_t(dims_[a]) + uint32_t(c);
    }
    return index;
  }

  // Replaces every count by the sum of itself and its two neighbours along `axis`, reading a
  // copy so that the inner loop runs over contiguous memory.
  void BoxSum(int axis, std::vector<uint32_t>& in) {
    in.swap(counts_);
    size_t stride = 1;
    for (int a = 0; a < axis; ++a) stride *= size_t(dims_[a]);
    const size_t n = size_t(dims_[axis]), block = stride * n;
    for (size_t outer = 0; outer < in.size(); outer += block) {
      for (size_t i = 0; i < n; ++i) {
        const uint32_t* mid = &in[outer + i * stride];
        const uint32_t* below = i > 0 ? mid - stride : nullptr;
        const uint32_t* above = i + 1 < n ? mid + stride : nullptr;
        uint32_t* out = &counts_[outer + i * stride];
        for (size_t k = 0; k < stride; ++k) {
          out[k] = mid[k] + (below ? below[k] : 0) + (above ? above[k] : 0);
        }
      }
    }
  }

  Vec3f min_;
  float inverse_voxel_;
  int dims_[3] = {1, 1, 1};
  std::vector<uint32_t> cells_;   // each point's voxel, or kNoCell
  std::vector<uint32_t> counts_;  // per voxel
};

}  // namespace

std::vector<float> EstimateSpacing(std::span<const Vec3f> positions) {
  std::vector<float> spacing(positions.size(), 0.0f);
  Box3f box;
  size_t finite = 0;
  for (const Vec3f& p : positions) {
    if (!p.allFinite()) continue;
    box.Extend(p);
    ++finite;
  }
  const float extent = box.Extent().maxCoeff();
  if (finite < 2 || !(extent > 0)) return spacing;

  // A surface of n points fills about resolution² voxels; start where each could hold a few.
  int resolution = kFinestResolution;
  while (resolution > kCoarsestResolution && double(resolution) * resolution > finite / 2.0) {
    resolution /= 2;
  }
  for (;; resolution /= 2) {
    const float voxel = extent / float(resolution);
    const VoxelCounts counts(box, voxel, positions);
    double total = 0;
    for (size_t i = 0; i < positions.size(); ++i) total += counts.Neighbours(i);
    if (total / double(finite) < kMinMeanNeighbours && resolution > kCoarsestResolution) continue;
    const float block = 3 * voxel;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size(), kGrain), [&](auto range) {
      for (size_t i = range.begin(); i < range.end(); ++i) {
        const uint32_t n = counts.Neighbours(i);
        spacing[i] = n == 0 ? 0.0f : block * std::sqrt(kBlockArea / float(n));
      }
    });
    return spacing;
  }
}

SplatCanvas::SplatCanvas(int width, int height)
    : width_(width), height_(height), pixels_(size_t(width) * size_t(height)) {
  assert(width >= 1 && height >= 1);
}

void SplatCanvas::DrawRows(const Splat& splat, int row_begin, int row_end) {
  const float x = splat.x, y = splat.y, radius = std::max(splat.radius, 0.7072f);
  if (!(x + radius >= 0 && x - radius < float(width_) && y + radius >= float(row_begin) &&
        y - radius < float(row_end))) {
    return;  // off these rows, or not a number
  }
  const float r2 = radius * radius;
  // Pixel px covers [px, px + 1); its centre is px + 0.5.
  const int x0 = std::max(int(std::floor(x - radius)), 0);
  const int x1 = std::min(int(std::floor(x + radius)), width_ - 1);
  const int y0 = std::max(int(std::floor(y - radius)), row_begin);
  const int y1 = std::min(int(std::floor(y + radius)), row_end - 1);
  for (int py = y0; py <= y1; ++py) {
    const float dy = float(py) + 0.5f - y;
    Pixel* row = &pixels_[Index(0, py)];
    for (int px = x0; px <= x1; ++px) {
      const float dx = float(px) + 0.5f - x;
      if (dx * dx + dy * dy > r2 || !(splat.depth > row[px].depth)) continue;
      row[px] = {splat.depth, splat.color};
    }
  }
}

namespace {

class SpanSource final : public SplatSource {
 public:
  explicit SpanSource(std::span<const Splat> splats) : splats_(splats) {}
  size_t size() const override { return splats_.size(); }
  Splat Place(size_t i) const override { return splats_[i]; }
  Rgb Color(size_t i, const Splat&) const override { return splats_[i].color; }

 private:
  std::span<const Splat> splats_;
};

}  // namespace

void SplatCanvas::DrawAll(std::span<const Splat> splats) { DrawAll(SpanSource(splats)); }

void SplatCanvas::DrawAll(const SplatSource& source) {
  // Two passes over fixed chunks of points: count each chunk's splats per band of rows, then
  // write them, coloured, into bins laid out band by band and, within a band, chunk by chunk,
  // which is index order. A splat spanning several bands goes into each. Bands own disjoint
  // rows, so they are drawn concurrently, and a band's pixels stay in cache.
  constexpr size_t kChunk = 64 * 1024;
  constexpr int kBandRows = 32;
  const size_t n = source.size(), chunks = (n + kChunk - 1) / kChunk;
  const size_t bands = size_t(height_ + kBandRows - 1) / kBandRows;
  auto band_range = [&](const Splat& s, size_t& first, size_t& last) {
    const float r = std::max(s.radius, 0.7072f);
    if (!(s.x + r >= 0 && s.x - r < float(width_) && s.y + r >= 0 && s.y - r < float(height_))) {
      return false;
    }
    first = size_t(std::clamp(int(std::floor(s.y - r)), 0, height_ - 1) / kBandRows);
    last = size_t(std::clamp(int(std::floor(s.y + r)), 0, height_ - 1) / kBandRows);
    return true;
  };
  std::vector<size_t> cursor(chunks * bands, 0);  // [chunk][band]: a count, then a position
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    size_t* counts = &cursor[c * bands];
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      size_t first = 0, last = 0;
      if (!band_range(source.Place(i), first, last)) continue;
      for (size_t b = first; b <= last; ++b) ++counts[b];
    }
  });
  std::vector<size_t> band_start(bands + 1, 0);
  size_t total = 0;
  for (size_t b = 0; b < bands; ++b) {
    band_start[b] = total;
    for (size_t c = 0; c < chunks; ++c) total += std::exchange(cursor[c * bands + b], total);
  }
  band_start[bands] = total;
  std::vector<Splat> binned(total);
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    size_t* next = &cursor[c * bands];
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      Splat s = source.Place(i);
      size_t first = 0, last = 0;
      if (!band_range(s, first, last)) continue;
      s.color = source.Color(i, s);
      for (size_t b = first; b <= last; ++b) binned[next[b]++] = s;
    }
  });
  tbb::parallel_for(size_t{0}, bands, [&](size_t b) {
    const int row_begin = int(b) * kBandRows, row_end = std::min(row_begin + kBandRows, height_);
    for (size_t k = band_start[b]; k < band_start[b + 1]; ++k) {
      DrawRows(binned[k], row_begin, row_end);
    }
  });
}

void SplatCanvas::CopyTo(Image& image, int left, int top) const {
  for (int y = 0; y < height_; ++y) {
    const int iy = top + y;
    if (iy < 0 || iy >= image.height()) continue;
    for (int x = 0; x < width_; ++x) {
      const int ix = left + x;
      if (ix < 0 || ix >= image.width() || !covered(x, y)) continue;
      image.set(ix, iy, color(x, y));
    }
  }
}

}  // namespace pcm
