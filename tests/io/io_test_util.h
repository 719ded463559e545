// Helpers for the io tests: hand-built PLY bodies in every encoding, seeded random clouds and
// reading a whole source while checking its chunks.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/io/point_file.h"

namespace pcm::testing {

// Encodes PLY records value by value in "ascii", "binary_little_endian" or "binary_big_endian".
class RecordEncoder {
 public:
  explicit RecordEncoder(std::string format) : format_(std::move(format)) {}

  void Scalar(const std::string& type, double value) {
    if (format_ == "ascii") {
      char text[40];
      bool integer = type != "float" && type != "double";
      std::snprintf(text, sizeof(text),
                    integer           ? "%.0f "
                    : type == "float" ? "%.9g "
                                      : "%.17g ",
                    value);
      body_ += text;
      return;
    }
    if (type == "char") Put<int8_t>(value);
    if (type == "uchar") Put<uint8_t>(value);
    if (type == "short") Put<int16_t>(value);
    if (type == "ushort") Put<uint16_t>(value);
    if (type == "int") Put<int32_t>(value);
    if (type == "uint") Put<uint32_t>(value);
    if (type == "float") Put<float>(value);
    if (type == "double") Put<double>(value);
  }
  void List(const std::string& count_type, const std::string& item_type,
            const std::vector<double>& items) {
    Scalar(count_type, static_cast<double>(items.size()));
    for (double item : items) Scalar(item_type, item);
  }
  void EndRecord() {
    if (format_ == "ascii") {
      if (!body_.empty() && body_.back() == ' ') body_.pop_back();
      body_ += "\n";
    }
  }
  const std::string& body() const { return body_; }

 private:
  template <typename T>
  void Put(double value) {
    T typed = static_cast<T>(value);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &typed, sizeof(T));
    if (format_ == "binary_big_endian") std::reverse(bytes, bytes + sizeof(T));
    body_.append(bytes, sizeof(T));
  }

  std::string format_;
  std::string body_;
};

// n points with coordinates in [-100, 100] and unit-ish normals, from a fixed seed.
inline PointBatch RandomCloud(size_t n, uint32_t seed, Attributes attributes) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-100.0f, 100.0f);
  std::uniform_real_distribution<float> component(-1.0f, 1.0f);
  PointBatch batch(attributes);
  batch.Resize(n);
  for (size_t i = 0; i < n; ++i) {
    batch.positions()[i] = Vec3f(coordinate(rng), coordinate(rng), coordinate(rng));
    if (attributes.normals)
      batch.normals()[i] = Vec3f(component(rng), component(rng), component(rng));
    if (attributes.features) batch.features()[i] = static_cast<Feature>(rng() % 3);
  }
  return batch;
}

// Reads every chunk of `path`; checks each chunk has at most chunk_points points.
inline Result<PointBatch> ReadAllChunks(const std::string& path, const ReadOptions& options,
                                        size_t* chunk_count = nullptr) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSource> source, OpenPointFile(path, options));
  PointBatch all(source->info().attributes);
  size_t chunks = 0;
  for (;;) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source->Next());
    if (chunk.empty()) break;
    EXPECT_LE(chunk.size(), options.chunk_points);
    EXPECT_EQ(chunk.attributes(), source->info().attributes);
    all.AppendAll(chunk);
    ++chunks;
  }
  if (chunk_count != nullptr) *chunk_count = chunks;
  return all;
}

// Exact equality of positions, normals and features.
inline void ExpectSameCloud(const PointBatch& actual, const PointBatch& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  ASSERT_EQ(actual.attributes(), expected.attributes());
  for (size_t i = 0; i < actual.size(); ++i) {
    ASSERT_EQ(actual.positions()[i], expected.positions()[i]) << "point " << i;
    if (expected.has_normals()) {
      ASSERT_EQ(actual.normals()[i], expected.normals()[i]) << "point " << i;
    }
    if (expected.has_features()) {
      ASSERT_EQ(actual.features()[i], expected.features()[i]) << "point " << i;
    }
  }
}

}  // namespace pcm::testing
