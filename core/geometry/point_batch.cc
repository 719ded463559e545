#include "core/geometry/point_batch.h"

#include <algorithm>
#include <utility>

#include "core/base/prefault.h"

namespace pcm {

const char* FeatureName(Feature feature) {
  switch (feature) {
    case Feature::kFlat:
      return "flat";
    case Feature::kCrease:
      return "crease";
    case Feature::kCorner:
      return "corner";
  }
  return "unknown";
}

PointBatch PointBatch::Clone() const {
  PointBatch copy(attributes_);
  copy.positions_ = positions_;
  copy.normals_ = normals_;
  copy.features_ = features_;
  return copy;
}

void PointBatch::Reserve(size_t n) {
  positions_.reserve(n);
  if (has_normals()) normals_.reserve(n);
  if (has_features()) features_.reserve(n);
}

namespace {

template <typename T>
void PrefaultNext(std::vector<T>& v, size_t n) {
  const size_t room = std::min(n, v.capacity() - v.size());
  PrefaultForWriting(v.data() + v.size(), room * sizeof(T));
}

}  // namespace

void PointBatch::PrefaultAppend(size_t n) {
  PrefaultNext(positions_, n);
  if (has_normals()) PrefaultNext(normals_, n);
  if (has_features()) PrefaultNext(features_, n);
}

void PointBatch::Resize(size_t n) {
  // Growing writes every new element, so prefaulting the pages adds nothing resident.
  ReserveForWriting(positions_, n);
  positions_.resize(n, Vec3f::Zero());
  if (has_normals()) {
    ReserveForWriting(normals_, n);
    normals_.resize(n, Vec3f::Zero());
  }
  if (has_features()) {
    ReserveForWriting(features_, n);
    features_.resize(n, Feature::kFlat);
  }
}

void PointBatch::Clear() {
  positions_.clear();
  normals_.clear();
  features_.clear();
}

void PointBatch::Release() {
  std::vector<Vec3f>().swap(positions_);
  std::vector<Vec3f>().swap(normals_);
  std::vector<Feature>().swap(features_);
}

void PointBatch::AppendFrom(const PointBatch& other, size_t i) {
  positions_.push_back(other.positions_[i]);
  if (has_normals()) normals_.push_back(other.has_normals() ? other.normals_[i] : Vec3f::Zero());
  if (has_features()) {
    features_.push_back(other.has_features() ? other.features_[i] : Feature::kFlat);
  }
}

void PointBatch::AppendAll(const PointBatch& other) {
  positions_.insert(positions_.end(), other.positions_.begin(), other.positions_.end());
  if (has_normals()) {
    if (other.has_normals()) {
      normals_.insert(normals_.end(), other.normals_.begin(), other.normals_.end());
    } else {
      normals_.resize(positions_.size(), Vec3f::Zero());
    }
  }
  if (has_features()) {
    if (other.has_features()) {
      features_.insert(features_.end(), other.features_.begin(), other.features_.end());
    } else {
      features_.resize(positions_.size(), Feature::kFlat);
    }
  }
}

void PointBatch::Swap(size_t i, size_t j) {
  std::swap(positions_[i], positions_[j]);
  if (has_normals()) std::swap(normals_[i], normals_[j]);
  if (has_features()) std::swap(features_[i], features_[j]);
}

}  // namespace pcm
