#include "server/wire.h"

#include <gtest/gtest.h>

namespace pcm::wire {
namespace {

PointBatch SomePoints(size_t n) {
  PointBatch points({.normals = true, .features = true});
  for (size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    points.Append(Vec3f(f, -f, 0.5f * f), Vec3f(0, 0, 1), static_cast<Feature>(i % 3));
  }
  return points;
}

TEST(WireTest, ChunksRoundTripBitForBit) {
  const PointBatch points = SomePoints(1'000);
  v1::PointChunk chunk;
  EncodeChunk(points, 100, 600, points.attributes(), &chunk);
  EXPECT_EQ(chunk.positions().size(), 500 * kPositionStride);
  EXPECT_EQ(chunk.normals().size(), 500 * kNormalStride);
  EXPECT_EQ(chunk.features().size(), 500 * kFeatureStride);
  auto decoded = DecodeChunk(chunk, points.attributes(), points.attributes(), {});
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->size(), 500u);
  for (size_t i = 0; i < 500; ++i) {
    EXPECT_EQ(decoded->positions()[i], points.positions()[100 + i]);
    EXPECT_EQ(decoded->normals()[i], points.normals()[100 + i]);
    EXPECT_EQ(decoded->features()[i], points.features()[100 + i]);
  }
  // Planes not wanted are checked, then dropped.
  auto positions_only = DecodeChunk(chunk, points.attributes(), {}, {});
  ASSERT_TRUE(positions_only.ok());
  EXPECT_FALSE(positions_only->has_normals());
  EXPECT_FALSE(positions_only->has_features());
}

TEST(WireTest, MalformedChunksNameTheChunkThePlaneAndTheValue) {
  const PointBatch points = SomePoints(10);
  v1::PointChunk chunk;
  EncodeChunk(points, 0, 10, points.attributes(), &chunk);
  const Attributes all = points.attributes();
  const ChunkPosition at{4, 4'000};

  v1::PointChunk short_normals = chunk;
  short_normals.mutable_normals()->resize(9 * kNormalStride);
  auto result = DecodeChunk(short_normals, all, all, at);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(result.status().message(),
            "chunk 4 (after 4000 points): normals holds 9 points, "
            "positions hold 10");

  v1::PointChunk bad_tag = chunk;
  (*bad_tag.mutable_features())[3] = 7;
  result = DecodeChunk(bad_tag, all, all, at);
  EXPECT_EQ(result.status().message(),
            "chunk 4 (after 4000 points): point 4003 of the stream "
            "has feature tag 7, allowed 0, 1, 2");

  v1::PointChunk missing = chunk;
  missing.clear_features();
  result = DecodeChunk(missing, all, all, at);
  EXPECT_NE(result.status().message().find("features holds 0 points"), std::string::npos)
      << result.status().message();
}

TEST(WireTest, OptionsAndSummaryRoundTrip) {
  SimplifyOptions options{.rate = 0.25, .target_points = 1234, .seed = 42};
  options.octree.leaf_capacity = 31;
  options.classify.plane_tolerance = 0.05;
  options.classify.use_plane_fit = false;
  auto back = FromProto(ToProto(options));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->rate, 0.25);
  EXPECT_EQ(back->target_points, 1234u);
  EXPECT_EQ(back->seed, 42u);
  EXPECT_EQ(back->octree.leaf_capacity, 31);
  EXPECT_EQ(back->classify.plane_tolerance, 0.05);
  EXPECT_FALSE(back->classify.use_plane_fit);

  // Unset fields are core defaults; bad values are refused with the field's name.
  auto defaults = FromProto(v1::SimplifyOptions());
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->rate, SimplifyOptions().rate);
  v1::SimplifyOptions bad;
  bad.set_rate(1.5);
  EXPECT_EQ(FromProto(bad).status().code(), StatusCode::kInvalidArgument);

  SimplifyJobSummary summary;
  summary.input_format = "ply binary_little_endian";
  summary.stats.input_points = 1000;
  summary.stats.output_points = 100;
  summary.stats.achieved_rate = 0.1;
  summary.stats.target_reached = false;
  summary.stats.shortfall = "why";
  summary.stats.leaves_by_class = {1, 2, 3, 4};
  summary.stats.leaves_by_rule = {5, 6, 7, 8, 9, 10};
  summary.stats.special_acting_as = {11, 12, 13, 14};
  summary.stats.points_by_feature = {15, 16, 17};
  summary.stats.seconds_analyze = 0.5;
  summary.seconds_total = 2.5;
  summary.outliers = 3;
  const SimplifyJobSummary copy = FromProto(ToProto(summary));
  EXPECT_EQ(copy.input_format, summary.input_format);
  EXPECT_EQ(copy.stats.shortfall, "why");
  EXPECT_FALSE(copy.stats.target_reached);
  EXPECT_EQ(copy.stats.leaves_by_class, summary.stats.leaves_by_class);
  EXPECT_EQ(copy.stats.leaves_by_rule, summary.stats.leaves_by_rule);
  EXPECT_EQ(copy.stats.special_acting_as, summary.stats.special_acting_as);
  EXPECT_EQ(copy.stats.points_by_feature, summary.stats.points_by_feature);
  EXPECT_EQ(copy.stats.seconds_analyze, 0.5);
  EXPECT_EQ(copy.seconds_total, 2.5);
  EXPECT_EQ(copy.outliers, 3u);
  RefineJobSummary refined;
  refined.outliers = 2;
  EXPECT_EQ(FromProto(ToProto(refined)).outliers, 2u);
}

TEST(WireTest, StatusCodesMapOneToOne) {
  for (int code = 1; code <= 15; ++code) {
    const Status status(static_cast<StatusCode>(code), "m");
    const grpc::Status mapped = ToGrpcStatus(status);
    EXPECT_EQ(static_cast<int>(mapped.error_code()), code);
    EXPECT_EQ(FromGrpcStatus(mapped).code(), status.code());
  }
  EXPECT_TRUE(ToGrpcStatus(Status::Ok()).ok());
}

}  // namespace
}  // namespace pcm::wire
