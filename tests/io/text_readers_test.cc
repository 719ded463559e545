// XYZ and OFF point reading: round trips, separators, comments, chunking, malformed input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/io/point_file.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr uint32_t kSeed = 7321;

std::string Format(float v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

// One line per point: x y z [nx ny nz], joined by `separator`.
std::string TextLines(const PointBatch& cloud, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Vec3f& p = cloud.positions()[i];
    text += Format(p.x()) + separator + Format(p.y()) + separator + Format(p.z());
    if (cloud.has_normals()) {
      for (int a = 0; a < 3; ++a) text += separator + Format(cloud.normals()[i][a]);
    }
    text += "\n";
  }
  return text;
}

Status ReadError(const std::string& path) {
  Result<PointBatch> read = ReadPointFile(path);
  return read.ok() ? Status::Ok() : read.status();
}

class TextReaderTest : public ::testing::Test {
 protected:
  Status ErrorFor(const std::string& name, const std::string& contents) {
    WriteFile(dir_.File(name), contents);
    return ReadError(dir_.File(name));
  }
  ScratchDir dir_;
};

TEST_F(TextReaderTest, XyzThreeAndSixColumnsRoundTrip) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (bool normals : {false, true}) {
    for (std::string separator : {" ", "\t", ",", ", "}) {
      PointBatch cloud = RandomCloud(500, kSeed, Attributes{.normals = normals});
      std::string path = dir_.File("cloud.xyz");
      WriteFile(path, "# made by the test\n\n" + TextLines(cloud, separator) + "\n");
      Result<std::unique_ptr<PointSource>> source = OpenPointFile(path);
      ASSERT_TRUE(source.ok()) << source.status().ToString();
      EXPECT_EQ((*source)->info().format, "xyz");
      EXPECT_FALSE((*source)->info().point_count.has_value());
      EXPECT_EQ((*source)->info().attributes.normals, normals);
      Result<PointBatch> read = ReadPointFile(path);
      ASSERT_TRUE(read.ok()) << read.status().ToString();
      ExpectSameCloud(*read, cloud);  // %.9g round-trips a float exactly
    }
  }
}

TEST_F(TextReaderTest, XyzCommentsCrlfAndSigns) {
  std::string path = dir_.File("signs.txt");
  WriteFile(path, "  # leading comment\r\n+1.5 -2e-3 .25\r\n# between\r\n\r\n1E2,+0,-0\r\n3 4 5");
  Result<PointBatch> read = ReadPointFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 3u);
  EXPECT_EQ(read->positions()[0], Vec3f(1.5f, -2e-3f, 0.25f));
  EXPECT_EQ(read->positions()[1], Vec3f(100, 0, 0));
  EXPECT_EQ(read->positions()[2], Vec3f(3, 4, 5));
}

TEST_F(TextReaderTest, XyzChunksOfAThousand) {
  PointBatch cloud = RandomCloud(200'000, kSeed, Attributes{.normals = true});
  std::string path = dir_.File("big.xyz");
  WriteFile(path, TextLines(cloud, " "));
  ReadOptions options;
  options.chunk_points = 1000;
  size_t chunks = 0;
  Result<PointBatch> read = ReadAllChunks(path, options, &chunks);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(chunks, 200u);
  ExpectSameCloud(*read, cloud);

  options.read_normals = false;
  Result<PointBatch> plain = ReadAllChunks(path, options);
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->has_normals());
  EXPECT_EQ(plain->size(), 200'000u);
}

TEST_F(TextReaderTest, XyzErrors) {
  Status status = ErrorFor("empty.xyz", "");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("empty.xyz"), HasSubstr("empty file")));

  status = ErrorFor("comments.xyz", "# nothing\n\n# here\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("comments.xyz"), HasSubstr("zero points")));

  status = ErrorFor("cols.xyz", "# c\n1 2 3 4\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("cols.xyz:2:"), HasSubstr("4 values"),
                                      HasSubstr("expected 3 (x y z) or 6")));

  status = ErrorFor("mixed.xyz", "1 2 3\n4 5 6\n1 2 3 0 0 1\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("mixed.xyz:3:"), HasSubstr("6 values, expected 3"),
                                      HasSubstr("first data line, line 1")));

  status = ErrorFor("text.csv", "x,y,z\n1,2,3\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("text.csv:1:"), HasSubstr("non-numeric value 'x'"),
                                      HasSubstr("column 1")));

  status = ErrorFor("nan.xyz", "1 2 3\n\n4 nan 6\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("nan.xyz:3:"), HasSubstr("point index 1"),
                                      HasSubstr("non-finite"), HasSubstr("y = nan")));

  status = ErrorFor("inf.pts", "1 2 inf\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("inf.pts:1:"), HasSubstr("z = inf")));

  status = ErrorFor("binary.xyz", "1 2 3\n" + std::string(3 << 20, '\x01'));
  EXPECT_THAT(status.message(), AllOf(HasSubstr("binary.xyz:2:"), HasSubstr("line longer than")));

  status = ErrorFor("missing.xyz", "1 2 3\n4 5\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("missing.xyz:2:"), HasSubstr("2 values")));
}

TEST_F(TextReaderTest, OffRoundTripWithAndWithoutNormals) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (bool normals : {false, true}) {
    PointBatch cloud = RandomCloud(300, kSeed, Attributes{.normals = normals});
    std::string path = dir_.File("cloud.off");
    WriteFile(path, std::string(normals ? "NOFF" : "OFF") + "\n# comment\n300 2 0\n\n" +
                        TextLines(cloud, " ") + "3 0 1 2\n4 0 1 2 3 # quad\n");
    Result<std::unique_ptr<PointSource>> source = OpenPointFile(path);
    ASSERT_TRUE(source.ok()) << source.status().ToString();
    EXPECT_EQ((*source)->info().format, "off");
    EXPECT_EQ((*source)->info().point_count, 300u);
    Result<PointBatch> read = ReadPointFile(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    ExpectSameCloud(*read, cloud);
  }
}

TEST_F(TextReaderTest, OffCountsOnTheMagicLine) {
  std::string path = dir_.File("inline.off");
  WriteFile(path, "OFF 2 0 0\n1 2 3 # first\n4 5 6\n");
  Result<PointBatch> read = ReadPointFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ(read->positions()[1], Vec3f(4, 5, 6));
}

TEST_F(TextReaderTest, OffChunks) {
  PointBatch cloud = RandomCloud(2500, kSeed, Attributes{});
  std::string path = dir_.File("chunks.off");
  WriteFile(path, "OFF\n2500 0 0\n" + TextLines(cloud, " "));
  ReadOptions options;
  options.chunk_points = 1000;
  size_t chunks = 0;
  Result<PointBatch> read = ReadAllChunks(path, options, &chunks);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(chunks, 3u);
  ExpectSameCloud(*read, cloud);
}

TEST_F(TextReaderTest, OffErrors) {
  Status status = ErrorFor("magic.off", "OFX\n1 0 0\n1 2 3\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("magic.off:1:"), HasSubstr("bad magic"), HasSubstr("'OFX'")));

  status = ErrorFor("empty.off", "");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("empty.off"), HasSubstr("empty file")));

  status = ErrorFor("counts.off", "OFF\n# c\nthree 0 0\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("counts.off:3:"), HasSubstr("malformed counts"),
                                      HasSubstr("'three'")));

  status = ErrorFor("zero.off", "OFF\n0 0 0\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("zero.off:2:"), HasSubstr("zero points")));

  // A count the file's size cannot hold, refused before anything is allocated for it.
  status = ErrorFor("huge.off", "OFF\n1000000000000 0 0\n1 2 3\n");
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("huge.off:2: truncated"), HasSubstr("1000000000000 vertices"),
                    HasSubstr("6 bytes after it"), HasSubstr("byte 28")));

  status = ErrorFor("short.off", "OFF\n3 0 0\n1 2 3\n4 5 6\n");
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("short.off:4:"), HasSubstr("truncated"), HasSubstr("2 of 3")));

  status = ErrorFor("long.off", "OFF\n2 0 0\n1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("long.off:5:"), HasSubstr("trailing data"),
                                      HasSubstr("2 declared points")));

  status = ErrorFor("text.off", "OFF\n2 0 0\n1 2 3\n4 five 6\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("text.off:4:"), HasSubstr("non-numeric"),
                                      HasSubstr("'five'"), HasSubstr("point index 1")));

  status = ErrorFor("nan.off", "OFF\n1 0 0\nnan 2 3\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("nan.off:3:"), HasSubstr("point index 0"),
                                      HasSubstr("non-finite"), HasSubstr("x = nan")));

  status = ErrorFor("cols.off", "OFF\n1 0 0\n1 2 3 4\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("cols.off:3:"), HasSubstr("4 values, expected 3")));
}

}  // namespace
}  // namespace pcm::testing
