// A batch of points: contiguous positions plus a fixed, typed set of optional attributes.
// Move-only, so a batch of millions of points is never copied by accident.
#pragma once

#include <Eigen/Core>

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pcm {

using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;

// The feature tag every simplified point carries (docs/algorithms.md §2); the PLY `feature` values.
enum class Feature : uint8_t { kFlat = 0, kCrease = 1, kCorner = 2 };
inline constexpr int kFeatureCount = 3;
const char* FeatureName(Feature feature);

// Which optional attributes a batch carries.
struct Attributes {
  bool normals = false;
  bool features = false;
  friend bool operator==(const Attributes&, const Attributes&) = default;
};

class PointBatch {
 public:
  PointBatch() = default;
  explicit PointBatch(Attributes attributes) : attributes_(attributes) {}
  PointBatch(PointBatch&&) noexcept = default;
  PointBatch& operator=(PointBatch&&) noexcept = default;
  PointBatch(const PointBatch&) = delete;
  PointBatch& operator=(const PointBatch&) = delete;

  // An explicit deep copy, for the rare caller that needs one.
  PointBatch Clone() const;

  size_t size() const { return positions_.size(); }
  bool empty() const { return positions_.empty(); }
  const Attributes& attributes() const { return attributes_; }
  bool has_normals() const { return attributes_.normals; }
  bool has_features() const { return attributes_.features; }

  std::span<const Vec3f> positions() const { return positions_; }
  std::span<Vec3f> positions() { return positions_; }
  // Empty unless has_normals().
  std::span<const Vec3f> normals() const { return normals_; }
  std::span<Vec3f> normals() { return normals_; }
  // Empty unless has_features().
  std::span<const Feature> features() const { return features_; }
  std::span<Feature> features() { return features_; }

  void Reserve(size_t n);
  // Maps the pages that the next `n` appended points will take in the reserved capacity (as far
  // as it reaches) in one call, rather than a page fault per page (PrefaultForWriting).
  void PrefaultAppend(size_t n);
  // New points get zero normals and flat tags where those attributes exist.
  void Resize(size_t n);
  void Clear();
  // Frees the memory, not only the contents.
  void Release();

  // REQUIRES: the attribute arguments match attributes() (extra ones are ignored).
  void Append(const Vec3f& position) {
    assert(!has_normals() && !has_features());
    positions_.push_back(position);
  }
  void Append(const Vec3f& position, const Vec3f& normal) {
    assert(has_normals() && !has_features());
    positions_.push_back(position);
    normals_.push_back(normal);
  }
  void Append(const Vec3f& position, const Vec3f& normal, Feature feature) {
    assert(has_normals() && has_features());
    positions_.push_back(position);
    normals_.push_back(normal);
    features_.push_back(feature);
  }
  // Appends point i of `other`, taking the attributes both batches have (others get defaults).
  void AppendFrom(const PointBatch& other, size_t i);
  // Appends all of `other` in the same way.
  void AppendAll(const PointBatch& other);

  // Swaps points i and j in every attribute array.
  void Swap(size_t i, size_t j);

 private:
  Attributes attributes_;
  std::vector<Vec3f> positions_;
  std::vector<Vec3f> normals_;
  std::vector<Feature> features_;
};

}  // namespace pcm
