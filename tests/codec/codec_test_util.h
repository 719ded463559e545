// What the codec tests share: the round-trip property, and clouds to code.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "core/codec/block_codec.h"
#include "core/codec/pcmz_stream.h"

namespace pcm::codec {

using Key = std::tuple<float, float, float, int, float, float, float>;

// The points as a sorted list of (position, tag, normal): the block's order is the codec's.
inline std::vector<Key> Sorted(const PointBatch& points) {
  std::vector<Key> keys;
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points.positions()[i];
    const int tag = points.has_features() ? int(points.features()[i]) : 0;
    const Vec3f n = points.has_normals() ? points.normals()[i] : Vec3f::Zero();
    keys.emplace_back(p.x(), p.y(), p.z(), tag, n.x(), n.y(), n.z());
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

inline PointBatch Quantized(const PointBatch& points, double step) {
  PointBatch out = points.Clone();
  for (Vec3f& p : out.positions()) {
    for (int a = 0; a < 3; ++a) p[a] = GridValue(GridCell(p[a], step), step);
  }
  return out;
}

// Each decoded point is an input point on the grid, with the same tag, and a normal within the
// tolerance of that point's and on its side. Points are matched by (position, tag) and the
// normal's closeness, each input point used once.
inline void ExpectRoundTrip(const PointBatch& input, const PointBatch& decoded,
                            const BlockFormat& format) {
  ASSERT_EQ(decoded.size(), input.size());
  const PointBatch expected = Quantized(input, format.step);
  std::vector<size_t> order(expected.size()), decoded_order(decoded.size());
  auto by_position = [](const PointBatch& b) {
    return [&b](size_t x, size_t y) {
      const Vec3f &p = b.positions()[x], &q = b.positions()[y];
      return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
    };
  };
  for (size_t i = 0; i < order.size(); ++i) order[i] = decoded_order[i] = i;
  std::stable_sort(order.begin(), order.end(), by_position(expected));
  std::stable_sort(decoded_order.begin(), decoded_order.end(), by_position(decoded));
  const double cos_tolerance = std::cos(format.normals.tolerance_degrees * std::numbers::pi / 180);
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t e = order[k], d = decoded_order[k];
    ASSERT_EQ(decoded.positions()[d], expected.positions()[e]) << "point " << k;
    if (format.planes.features && format.planes.normals) {
      // Points in one cell may come out in another order: the tag and normal are checked
      // against the best of the cell's input points.
      bool matched = false;
      for (size_t j = k; j < order.size() && !matched; ++j) {
        const size_t c = order[j];
        if (expected.positions()[c] != expected.positions()[e]) break;
        matched = expected.features()[c] == decoded.features()[d] &&
                  expected.normals()[c].dot(decoded.normals()[d]) >= cos_tolerance - 1e-6;
      }
      for (size_t j = k; j-- > 0 && !matched;) {
        const size_t c = order[j];
        if (expected.positions()[c] != expected.positions()[e]) break;
        matched = expected.features()[c] == decoded.features()[d] &&
                  expected.normals()[c].dot(decoded.normals()[d]) >= cos_tolerance - 1e-6;
      }
      ASSERT_TRUE(matched) << "point " << k << ": no input point in its cell has its tag and a "
                           << "normal within the tolerance";
    }
  }
}

inline BlockFormat FormatFor(const PointBatch& points, Attributes planes, double tolerance = 5) {
  BlockFormat format;
  format.step = DerivedStep(points.positions());
  format.planes = planes;
  format.normals.tolerance_degrees = tolerance;
  format.normals.bits = OctBitsFor(tolerance);
  return format;
}

inline PointBatch Tagged(PointBatch points, uint64_t seed) {
  PointBatch out({.normals = true, .features = true});
  std::mt19937_64 random(seed);
  std::discrete_distribution<int> tag({85, 12, 3});
  for (size_t i = 0; i < points.size(); ++i) {
    out.Append(points.positions()[i], points.normals()[i], static_cast<Feature>(tag(random)));
  }
  return out;
}

}  // namespace pcm::codec
