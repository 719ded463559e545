#include "core/codec/normal_coder.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/codec/octahedral.h"

namespace pcm::codec {

namespace {

enum Mode : int { kRepeat = 0, kFit = 1, kExplicit = 2 };

constexpr int kWindow = 8;     // decoded points on either side that a fit looks at
constexpr int kFitPoints = 8;  // the nearest of them, with the point itself, fitted

// The unit normal of the plane through the point and its nearest neighbours among the window
// around it in the block's order, or nothing when they do not span a plane. Encoder and decoder
// run this same code on the same decoded positions.
std::optional<Vec3f> FitNormal(std::span<const Vec3f> positions, size_t i) {
  const size_t first = i >= kWindow ? i - kWindow : 0;
  const size_t last = std::min(positions.size(), i + kWindow + 1);
  std::pair<float, uint32_t> near[2 * kWindow + 1];
  int n = 0;
  for (size_t j = first; j < last; ++j) {
    near[n++] = {(positions[j] - positions[i]).squaredNorm(), static_cast<uint32_t>(j)};
  }
  const int take = std::min(n, kFitPoints + 1);
  std::partial_sort(near, near + take, near + n);
  if (take < 3) return std::nullopt;
  Vec3d mean = Vec3d::Zero();
  for (int k = 0; k < take; ++k) mean += positions[near[k].second].cast<double>();
  mean /= take;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int k = 0; k < take; ++k) {
    const Vec3d d = positions[near[k].second].cast<double>() - mean;
    covariance += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance);
  const Vec3d values = solver.eigenvalues();
  // Collinear or coincident points fix no plane.
  if (!(values[1] > 1e-6 * values[2]) || !std::isfinite(values[0])) return std::nullopt;
  const Vec3d normal = solver.eigenvectors().col(0);
  if (!normal.allFinite() || normal.norm() < 0.5) return std::nullopt;
  return normal.normalized().cast<float>();
}

Vec3f Oriented(const Vec3f& fit, const Vec3f& reference) {
  return fit.dot(reference) >= 0 ? fit : Vec3f(-fit);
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

std::vector<Vec3f> EncodeNormals(std::span<const Vec3f> positions,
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
    } else if (std::optional<Vec3f> fit = FitNormal(positions, i)) {
      const Vec3f oriented = Oriented(*fit, reference);
      const float along = oriented.dot(truth);
      if (std::abs(along) >= cos_tolerance) {
        mode = kFit;
        decoded[i] = along >= 0 ? oriented : Vec3f(-oriented);
        if (i > 0) coder.Encode(models.is_repeat[previous_mode][tag], false);
        coder.Encode(models.is_fit[previous_mode][tag], true);
        coder.Encode(models.flip[std::abs(oriented.dot(reference)) < 0.5f], along < 0);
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

std::vector<Vec3f> DecodeNormals(std::span<const Vec3f> positions,
                                 std::span<const Feature> features, const NormalCoding& coding,
                                 RangeDecoder& coder) {
  Models models;
  std::vector<Vec3f> decoded(positions.size());
  int previous_mode = kExplicit;
  OctCell previous_cell{1u << (coding.bits - 1), 1u << (coding.bits - 1)};
  const int64_t top = (int64_t{1} << coding.bits) - 1;
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3f reference = i > 0 ? decoded[i - 1] : kFirstReference;
    const int tag = TagOf(features, i);
    Mode mode = kExplicit;
    if (i > 0 && coder.Decode(models.is_repeat[previous_mode][tag])) {
      mode = kRepeat;
      decoded[i] = decoded[i - 1];
    } else if (coder.Decode(models.is_fit[previous_mode][tag])) {
      mode = kFit;
      // A fit the encoder chose exists here too; corrupted bytes may ask for one that does not,
      // which decodes as the reference rather than anything undefined.
      const Vec3f oriented = Oriented(FitNormal(positions, i).value_or(reference), reference);
      const bool flip = coder.Decode(models.flip[std::abs(oriented.dot(reference)) < 0.5f]);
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
