#include "core/codec/normal_coder.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/codec/lattice_plane.h"
#include "core/codec/octahedral.h"

namespace pcm::codec {

namespace {

enum Mode : int { kRepeat = 0, kFit = 1, kExplicit = 2 };

constexpr int kWindow = 8;     // decoded points on either side that a fit looks at
constexpr int kFitPoints = 8;  // the nearest of them, with the point itself, fitted

// Float arithmetic in a stated order, so that a decoder written elsewhere gets the same bits.
float Dot(const Vec3f& a, const Vec3f& b) { return a.x() * b.x() + a.y() * b.y() + a.z() * b.z(); }

// n / |n| in double, rounded to float.
Vec3f UnitOf(const LatticeVector& n) {
  const double length = std::sqrt(double(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
  return Vec3f(float(n[0] / length), float(n[1] / length), float(n[2] / length));
}

// The unit normal of the plane through the point and its nearest neighbours among the window
// around it in the block's order (the nearest by exact squared distance on the grid, ties to the
// earlier point), from the lattice plane (core/codec/lattice_plane.h): encoder and decoder, or any
// other decoder, find the same one.
Vec3f FitNormal(std::span<const GridPoint> cells, size_t i) {
  const size_t first = i >= kWindow ? i - kWindow : 0;
  const size_t last = std::min(cells.size(), i + kWindow + 1);
  std::pair<int64_t, uint32_t> near[2 * kWindow + 1];
  int n = 0;
  for (size_t j = first; j < last; ++j) {
    int64_t d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += (cells[j][a] - cells[i][a]) * (cells[j][a] - cells[i][a]);
    near[n++] = {d2, static_cast<uint32_t>(j)};
  }
  const int take = std::min(n, kFitPoints + 1);
  std::partial_sort(near, near + take, near + n);
  GridPoint points[kFitPoints + 1];
  for (int k = 0; k < take; ++k) points[k] = cells[near[k].second];
  return UnitOf(FitLatticePlane(std::span(points, take)).normal);
}

Vec3f Oriented(const Vec3f& fit, const Vec3f& reference) {
  return Dot(fit, reference) >= 0 ? fit : Vec3f(-fit);
}

struct Models {
  BitModel is_repeat[3][kFeatureCount];  // by previous mode, and this point's tag
  BitModel is_fit[3][kFeatureCount];
  BitModel flip[2];  // by whether the fit leans far from the reference
  ExpGolombModel du, dv;
};

uint32_t ZigZag(int32_t v) {
  return (static_cast<uint32_t>(v) << 1) ^ static_cast<uint32_t>(v >> 31);
}
int32_t UnZigZag(uint32_t v) { return static_cast<int32_t>(v >> 1) ^ -static_cast<int32_t>(v & 1); }

int TagOf(std::span<const Feature> features, size_t i) {
  return features.empty() ? 0 : static_cast<int>(features[i]);
}

const Vec3f kFirstReference = Vec3f::UnitZ();

}  // namespace

int OctBitsFor(double tolerance_degrees) {
  const double tolerance = tolerance_degrees * std::numbers::pi / 180;
  for (int bits = 4; bits < 16; ++bits) {
    // A cell spans 2 / (2^bits - 1) of the map; the map stretches angles by at most about 2.
    if (2.0 / ((1u << bits) - 1) * 2 <= tolerance / 2) return bits;
  }
  return 16;
}

std::vector<Vec3f> EncodeNormals(std::span<const GridPoint> cells,
                                 std::span<const Feature> features, std::span<const Vec3f> normals,
                                 const NormalCoding& coding, RangeEncoder& coder) {
  const float cos_tolerance =
      static_cast<float>(std::cos(coding.tolerance_degrees * std::numbers::pi / 180));
  Models models;
  std::vector<Vec3f> decoded(normals.size());
  int previous_mode = kExplicit;
  OctCell previous_cell{1u << (coding.bits - 1), 1u << (coding.bits - 1)};
  for (size_t i = 0; i < normals.size(); ++i) {
    const Vec3f& truth = normals[i];
    const Vec3f reference = i > 0 ? decoded[i - 1] : kFirstReference;
    const int tag = TagOf(features, i);
    Mode mode = kExplicit;
    if (i > 0 && decoded[i - 1].dot(truth) >= cos_tolerance) {
      mode = kRepeat;
      decoded[i] = decoded[i - 1];
    } else {
      const Vec3f oriented = Oriented(FitNormal(cells, i), reference);
      const float along = oriented.dot(truth);
      if (std::abs(along) >= cos_tolerance) {
        mode = kFit;
        decoded[i] = along >= 0 ? oriented : Vec3f(-oriented);
        if (i > 0) coder.Encode(models.is_repeat[previous_mode][tag], false);
        coder.Encode(models.is_fit[previous_mode][tag], true);
        coder.Encode(models.flip[std::abs(Dot(oriented, reference)) < 0.5f], along < 0);
      }
    }
    if (mode == kRepeat) coder.Encode(models.is_repeat[previous_mode][tag], true);
    if (mode == kExplicit) {
      if (i > 0) coder.Encode(models.is_repeat[previous_mode][tag], false);
      coder.Encode(models.is_fit[previous_mode][tag], false);
      const OctCell cell = OctQuantize(truth, coding.bits);
      models.du.Encode(coder, ZigZag(int32_t(cell.u) - int32_t(previous_cell.u)));
      models.dv.Encode(coder, ZigZag(int32_t(cell.v) - int32_t(previous_cell.v)));
      decoded[i] = OctNormal(cell, coding.bits);
    }
    previous_cell = OctQuantize(decoded[i], coding.bits);
    previous_mode = mode;
  }
  return decoded;
}

std::vector<Vec3f> DecodeNormals(std::span<const GridPoint> cells,
                                 std::span<const Feature> features, const NormalCoding& coding,
                                 RangeDecoder& coder) {
  Models models;
  std::vector<Vec3f> decoded(cells.size());
  int previous_mode = kExplicit;
  OctCell previous_cell{1u << (coding.bits - 1), 1u << (coding.bits - 1)};
  const int64_t top = (int64_t{1} << coding.bits) - 1;
  for (size_t i = 0; i < cells.size(); ++i) {
    const Vec3f reference = i > 0 ? decoded[i - 1] : kFirstReference;
    const int tag = TagOf(features, i);
    Mode mode = kExplicit;
    if (i > 0 && coder.Decode(models.is_repeat[previous_mode][tag])) {
      mode = kRepeat;
      decoded[i] = decoded[i - 1];
    } else if (coder.Decode(models.is_fit[previous_mode][tag])) {
      mode = kFit;
      const Vec3f oriented = Oriented(FitNormal(cells, i), reference);
      const bool flip = coder.Decode(models.flip[std::abs(Dot(oriented, reference)) < 0.5f]);
      decoded[i] = flip ? Vec3f(-oriented) : oriented;
    }
    if (mode == kExplicit) {
      const int64_t u = int64_t{previous_cell.u} + UnZigZag(models.du.Decode(coder));
      const int64_t v = int64_t{previous_cell.v} + UnZigZag(models.dv.Decode(coder));
      const OctCell cell{uint32_t(std::clamp<int64_t>(u, 0, top)),
                         uint32_t(std::clamp<int64_t>(v, 0, top))};
      decoded[i] = OctNormal(cell, coding.bits);
    }
    previous_cell = OctQuantize(decoded[i], coding.bits);
    previous_mode = mode;
  }
  return decoded;
}

}  // namespace pcm::codec
