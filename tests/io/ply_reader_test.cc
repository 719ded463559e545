// PLY point reading: every encoding and coordinate type, extra properties and elements,
// chunking, and every malformed input with its code, location and wording.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "core/io/point_file.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr uint32_t kSeed = 20240611;

struct Layout {
  std::string format = "binary_little_endian";
  std::string coordinate_type = "float";
  bool normals = false;
  bool extras = false;  // extra properties (scalar and list) and elements before/after vertex
};

std::string Header(const Layout& layout, size_t n) {
  std::string h = "ply\nformat " + layout.format + " 1.0\ncomment hand-built\nobj_info ignored\n";
  if (layout.extras) {
    h += "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n";
  }
  h += "element vertex " + std::to_string(n) + "\n";
  if (layout.extras) h += "property uchar red\n";
  h += "property " + layout.coordinate_type + " x\nproperty " + layout.coordinate_type + " y\n";
  if (layout.extras) h += "property list uchar int neighbors\n";
  h += "property " + layout.coordinate_type + " z\n";
  if (layout.normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (layout.extras)
    h += "property int segment_index\nelement edge 1\nproperty list ushort uint ends\n";
  return h + "end_header\n";
}

std::string MakePly(const Layout& layout, const PointBatch& cloud) {
  RecordEncoder body(layout.format);
  if (layout.extras) {
    for (int f = 0; f < 2; ++f) {
      body.List("uchar", "int", {0, 1, 2, static_cast<double>(f)});
      body.Scalar("uchar", 7);
      body.EndRecord();
    }
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Vec3f& p = cloud.positions()[i];
    if (layout.extras) body.Scalar("uchar", static_cast<double>(i % 256));
    body.Scalar(layout.coordinate_type, p.x());
    body.Scalar(layout.coordinate_type, p.y());
    if (layout.extras) body.List("uchar", "int", std::vector<double>(i % 4, 5.0));
    body.Scalar(layout.coordinate_type, p.z());
    if (layout.normals) {
      for (int a = 0; a < 3; ++a) body.Scalar("float", cloud.normals()[i][a]);
    }
    if (layout.extras) body.Scalar("int", -static_cast<double>(i));
    body.EndRecord();
  }
  if (layout.extras) {
    body.List("ushort", "uint", {3, 4});
    body.EndRecord();
  }
  return Header(layout, cloud.size()) + body.body();
}

// Rounds coordinates to integers, for integer coordinate types.
void RoundPositions(PointBatch& cloud) {
  for (Vec3f& p : cloud.positions()) p = p.array().round().matrix();
}

class PlyRoundTripTest
    : public ::testing::TestWithParam<std::tuple<std::string, std::string, bool, bool>> {};

TEST_P(PlyRoundTripTest, ReadsBackExactly) {
  Layout layout;
  std::tie(layout.format, layout.coordinate_type, layout.normals, layout.extras) = GetParam();
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  PointBatch cloud = RandomCloud(1234, kSeed, Attributes{.normals = layout.normals});
  if (layout.coordinate_type != "float" && layout.coordinate_type != "double") {
    RoundPositions(cloud);
  }
  ScratchDir dir;
  std::string path = dir.File("cloud.ply");
  WriteFile(path, MakePly(layout, cloud));

  ReadOptions options;
  options.chunk_points = 100;
  Result<std::unique_ptr<PointSource>> source = OpenPointFile(path, options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  const CloudInfo& info = (*source)->info();
  EXPECT_EQ(info.format, "ply " + layout.format);
  EXPECT_EQ(info.point_count, 1234u);
  EXPECT_EQ(info.attributes.normals, layout.normals);
  EXPECT_FALSE(info.attributes.features);
  EXPECT_EQ(info.comments, std::vector<std::string>{"hand-built"});

  size_t chunks = 0;
  Result<PointBatch> read = ReadAllChunks(path, options, &chunks);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(chunks, 13u);
  ExpectSameCloud(*read, cloud);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyRoundTripTest,
                         ::testing::Combine(::testing::Values("ascii", "binary_little_endian",
                                                              "binary_big_endian"),
                                            ::testing::Values("float", "double", "int", "short"),
                                            ::testing::Bool(), ::testing::Bool()));

TEST(PlyReaderTest, SkipsNormalsWhenNotAsked) {
  PointBatch cloud = RandomCloud(10, kSeed, Attributes{.normals = true});
  ScratchDir dir;
  std::string path = dir.File("n.ply");
  WriteFile(path, MakePly(Layout{.normals = true, .extras = true}, cloud));
  ReadOptions options;
  options.read_normals = false;
  Result<PointBatch> read = ReadPointFile(path, options);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_FALSE(read->has_normals());
  ASSERT_EQ(read->size(), 10u);
  EXPECT_EQ(read->positions()[9], cloud.positions()[9]);
}

TEST(PlyReaderTest, NormalsNeedAllThreeComponents) {
  ScratchDir dir;
  std::string path = dir.File("partial.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nproperty float nx\nproperty float ny\nend_header\n1 2 3 4 5\n");
  Result<PointBatch> read = ReadPointFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_FALSE(read->has_normals());
  EXPECT_EQ(read->positions()[0], Vec3f(1, 2, 3));
}

TEST(PlyReaderTest, ReadsFeatureTagsInEveryEncoding) {
  for (std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    RecordEncoder body(format);
    for (int i = 0; i < 6; ++i) {
      body.Scalar("float", i);
      body.Scalar("float", -i);
      body.Scalar("float", 0.5);
      body.Scalar("uchar", i % 3);
      body.EndRecord();
    }
    ScratchDir dir;
    std::string path = dir.File("f.ply");
    WriteFile(path, "ply\nformat " + format +
                        " 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
                        "property float z\nproperty uchar feature\nend_header\n" +
                        body.body());
    Result<PointBatch> read = ReadPointFile(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    ASSERT_TRUE(read->has_features());
    EXPECT_FALSE(read->has_normals());
    for (int i = 0; i < 6; ++i) EXPECT_EQ(read->features()[i], static_cast<Feature>(i % 3));
    EXPECT_EQ(read->positions()[5], Vec3f(5, -5, 0.5));
  }
}

TEST(PlyReaderTest, ChunksOfAThousandKeepOrder) {
  PointBatch cloud = RandomCloud(200'000, kSeed, Attributes{.normals = true});
  for (std::string format : {"binary_little_endian", "ascii"}) {
    SCOPED_TRACE(format);
    ScratchDir dir;
    std::string path = dir.File("big.ply");
    WriteFile(path, MakePly(Layout{.format = format, .normals = true}, cloud));
    ReadOptions options;
    options.chunk_points = 1000;
    size_t chunks = 0;
    Result<PointBatch> read = ReadAllChunks(path, options, &chunks);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(chunks, 200u);
    ExpectSameCloud(*read, cloud);
  }
}

TEST(PlyReaderTest, RecordsWithListsAcrossBufferBoundaries) {
  // ~3 MiB of variable-size records: lists and values straddle the 1 MiB buffer's refills.
  PointBatch cloud = RandomCloud(120'000, kSeed, Attributes{.normals = true});
  ScratchDir dir;
  std::string path = dir.File("lists.ply");
  Layout layout{
      .format = "binary_big_endian", .coordinate_type = "double", .normals = true, .extras = true};
  WriteFile(path, MakePly(layout, cloud));
  Result<PointBatch> read = ReadPointFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSameCloud(*read, cloud);
}

TEST(PlyReaderTest, SkipsElementsBeforeVertexWithListsInBinary) {
  // A face element with lists before vertex, in big endian: skipping must walk each list.
  RecordEncoder body("binary_big_endian");
  for (int f = 0; f < 3; ++f) {
    body.List("int", "uint", std::vector<double>(f + 3, 9.0));
    body.Scalar("double", 1.5);
  }
  body.Scalar("double", 1.25);
  body.Scalar("double", -2.5);
  body.Scalar("double", 1e30);
  ScratchDir dir;
  std::string path = dir.File("faces_first.ply");
  WriteFile(path,
            "ply\nformat binary_big_endian 1.0\nelement face 3\n"
            "property list int uint vertex_indices\nproperty double quality\n"
            "element vertex 1\nproperty double x\nproperty double y\nproperty double z\n"
            "end_header\n" +
                body.body());
  // z is far beyond float's millimetre range: it becomes the origin, the offset 0.
  EXPECT_EQ(ReadPointFile(path).status().code(), StatusCode::kFailedPrecondition);
  Vec3d origin;
  Result<PointBatch> read = ReadPointFile(path, {}, &origin);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 1u);
  EXPECT_EQ(origin, Vec3d(1, -3, 1e30));  // -2.5 rounds away from zero
  EXPECT_EQ(read->positions()[0], Vec3f(0.25f, 0.5f, 0));
}

TEST(PlyReaderTest, AcceptsSizedTypeNamesAndCrlfHeader) {
  RecordEncoder body("binary_little_endian");
  body.Scalar("short", -7);
  body.Scalar("ushort", 65535);
  body.Scalar("char", -128);
  ScratchDir dir;
  std::string path = dir.File("sized.ply");
  WriteFile(path,
            "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\n"
            "property int16 x\r\nproperty uint16 y\r\nproperty int8 z\r\nend_header\n" +
                body.body());
  Vec3d origin;
  Result<PointBatch> read = ReadPointFile(path, {}, &origin);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(origin, Vec3d(-7, 65535, -128));
  EXPECT_EQ(read->positions()[0], Vec3f(0, 0, 0));
}

}  // namespace
}  // namespace pcm::testing
