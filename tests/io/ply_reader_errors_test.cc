// Malformed PLY input: each case checks the code, the file name, the line or byte offset and a
// word naming the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/io/point_file.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// The first error from opening `path` and reading all of it, or OK.
Status ReadError(const std::string& path, const ReadOptions& options = {}) {
  Result<PointBatch> read = ReadPointFile(path, options);
  return read.ok() ? Status::Ok() : read.status();
}

constexpr const char* kXyzHeader = "property float x\nproperty float y\nproperty float z\n";

std::string AsciiPly(int count, const std::string& body) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(count) + "\n" + kXyzHeader +
         "end_header\n" + body;
}

std::string BinaryHeader(int count, const std::string& extra_properties = "") {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(count) + "\n" +
         kXyzHeader + extra_properties + "end_header\n";
}

std::string FloatRecords(const std::vector<std::array<float, 3>>& points) {
  RecordEncoder body("binary_little_endian");
  for (const auto& p : points) {
    for (float v : p) body.Scalar("float", v);
  }
  return body.body();
}

class PlyErrorTest : public ::testing::Test {
 protected:
  // Writes `contents` to a file named `name` and returns the first error reading it.
  Status ErrorFor(const std::string& name, const std::string& contents) {
    path_ = dir_.File(name);
    WriteFile(path_, contents);
    return ReadError(path_);
  }
  ScratchDir dir_;
  std::string path_;
};

TEST_F(PlyErrorTest, MissingFileIsNotFound) {
  Status status = ReadError(dir_.File("absent.ply"));
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_THAT(status.message(), HasSubstr("absent.ply"));
}

TEST_F(PlyErrorTest, EmptyFile) {
  Status status = ErrorFor("empty.ply", "");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("empty.ply"), HasSubstr("empty file")));
}

TEST_F(PlyErrorTest, BadMagic) {
  Status status = ErrorFor("magic.ply", "plx\nformat ascii 1.0\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("magic.ply:1:"), HasSubstr("bad magic"), HasSubstr("'plx'")));
}

TEST_F(PlyErrorTest, UnknownFormat) {
  Status status = ErrorFor("format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("format.ply:2:"), HasSubstr("unknown PLY format"),
                                      HasSubstr("binary_middle_endian"), HasSubstr("allowed")));
}

TEST_F(PlyErrorTest, UnknownPropertyType) {
  Status status =
      ErrorFor("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("type.ply:4:"), HasSubstr("unknown property type"),
                                      HasSubstr("float128"), HasSubstr("uchar")));
}

TEST_F(PlyErrorTest, HeaderWithoutEachCoordinate) {
  for (std::string missing : {"x", "y", "z"}) {
    std::string properties;
    for (std::string axis : {"x", "y", "z"}) {
      if (axis != missing) properties += "property float " + axis + "\n";
    }
    Status status = ErrorFor("no_" + missing + ".ply", "ply\nformat ascii 1.0\nelement vertex 1\n" +
                                                           properties + "end_header\n1 2\n");
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), AllOf(HasSubstr("no_" + missing + ".ply:3:"),
                                        HasSubstr("no '" + missing + "' property")));
  }
}

TEST_F(PlyErrorTest, HeaderWithoutEndHeader) {
  Status status = ErrorFor("open.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("open.ply:3:"), HasSubstr("truncated header"),
                                      HasSubstr("end_header")));
}

TEST_F(PlyErrorTest, NoVertexElement) {
  Status status = ErrorFor("novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("novertex.ply:4:"), HasSubstr("no 'vertex'")));
}

TEST_F(PlyErrorTest, ZeroPoints) {
  Status status = ErrorFor("zero.ply", AsciiPly(0, ""));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("zero.ply:3:"), HasSubstr("zero points")));
}

TEST_F(PlyErrorTest, AsciiFewerPointsThanDeclared) {
  Status status = ErrorFor("short.ply", AsciiPly(4, "1 2 3\n4 5 6\n"));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("short.ply:9:"), HasSubstr("truncated"), HasSubstr("2 of 4")));
}

TEST_F(PlyErrorTest, AsciiMorePointsThanDeclared) {
  Status status = ErrorFor("long.ply", AsciiPly(2, "1 2 3\n4 5 6\n\n7 8 9\n"));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("long.ply:11:"), HasSubstr("trailing data"),
                                      HasSubstr("2 declared points"), HasSubstr("'7 8 9'")));
}

TEST_F(PlyErrorTest, AsciiNonNumeric) {
  Status status = ErrorFor("text.ply", AsciiPly(2, "1 2 3\n4 abc 6\n"));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("text.ply:9:"), HasSubstr("non-numeric"), HasSubstr("'abc'"),
                    HasSubstr("'y'"), HasSubstr("point index 1")));
}

TEST_F(PlyErrorTest, AsciiWrongValueCount) {
  EXPECT_THAT(ErrorFor("few.ply", AsciiPly(1, "1 2\n")).message(),
              AllOf(HasSubstr("few.ply:8:"), HasSubstr("too few values")));
  EXPECT_THAT(ErrorFor("many.ply", AsciiPly(1, "1 2 3 4\n")).message(),
              AllOf(HasSubstr("many.ply:8:"), HasSubstr("extra value '4'")));
}

TEST_F(PlyErrorTest, AsciiNanAndInfinity) {
  Status status = ErrorFor("nan.ply", AsciiPly(3, "1 2 3\n4 5 6\nnan 0 0\n"));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("nan.ply:10:"), HasSubstr("point index 2"),
                                      HasSubstr("non-finite"), HasSubstr("x = nan")));
  status = ErrorFor("inf.ply", AsciiPly(1, "0 0 -inf\n"));
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("inf.ply:8:"), HasSubstr("point index 0"), HasSubstr("z = -inf")));
  // Finite as a double, infinite as a float.
  status = ErrorFor("huge.ply", AsciiPly(1, "0 1e300 0\n"));
  EXPECT_THAT(status.message(), AllOf(HasSubstr("huge.ply:8:"), HasSubstr("non-finite")));
}

TEST_F(PlyErrorTest, BinaryTruncated) {
  std::string header = BinaryHeader(10);
  std::string body = FloatRecords({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {1, 1, 1}, {2, 2, 2}});
  Status status = ErrorFor("cut.ply", header + body + "abc");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("cut.ply: byte " + std::to_string(header.size() + 60)),
                    HasSubstr("truncated"), HasSubstr("5 of 10 declared points")));
}

TEST_F(PlyErrorTest, BinaryTrailingBytes) {
  std::string header = BinaryHeader(2);
  Status status = ErrorFor("extra.ply", header + FloatRecords({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(
      status.message(),
      AllOf(HasSubstr("extra.ply: byte " + std::to_string(header.size() + 24)),
            HasSubstr("trailing data"), HasSubstr("12 bytes"), HasSubstr("2 declared points")));
}

TEST_F(PlyErrorTest, BinaryNanNamesPointAndOffset) {
  std::string header = BinaryHeader(4, "property uchar red\n");
  RecordEncoder body("binary_little_endian");
  for (int i = 0; i < 4; ++i) {
    body.Scalar("float", i);
    body.Scalar("float", i == 3 ? std::numeric_limits<double>::quiet_NaN() : 1.0);
    body.Scalar("float", 0);
    body.Scalar("uchar", 1);
  }
  Status status = ErrorFor("nan.ply", header + body.body());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("nan.ply: byte " + std::to_string(header.size() + 3 * 13 + 4)),
                    HasSubstr("point index 3"), HasSubstr("non-finite"), HasSubstr("y = nan")));
}

TEST_F(PlyErrorTest, BinaryInfinityInDoubleWithLists) {
  // Records with a list take the record-by-record path; the offset must still be exact.
  std::string header =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty list uchar int n\n"
      "property double x\nproperty double y\nproperty double z\nend_header\n";
  RecordEncoder body("binary_big_endian");
  body.List("uchar", "int", {1, 2});
  for (double v : {1.0, 2.0, 3.0}) body.Scalar("double", v);
  body.List("uchar", "int", {});
  for (double v : {1.0, 2.0, std::numeric_limits<double>::infinity()}) body.Scalar("double", v);
  Status status = ErrorFor("inf.ply", header + body.body());
  size_t offset = header.size() + (1 + 8 + 24) + 1 + 16;
  EXPECT_THAT(status.message(), AllOf(HasSubstr("inf.ply: byte " + std::to_string(offset)),
                                      HasSubstr("point index 1"), HasSubstr("z = inf")));
}

TEST_F(PlyErrorTest, BinaryTruncatedInsideList) {
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nproperty list uchar int n\nend_header\n";
  RecordEncoder body("binary_little_endian");
  for (int i = 0; i < 3; ++i) body.Scalar("float", i);
  body.List("uchar", "int", {1});
  for (int i = 0; i < 3; ++i) body.Scalar("float", i);
  body.Scalar("uchar", 5);  // 5 items announced, one present
  body.Scalar("int", 1);
  Status status = ErrorFor("list.ply", header + body.body());
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("list.ply: byte"), HasSubstr("truncated"), HasSubstr("1 of 3")));
}

TEST_F(PlyErrorTest, TruncatedElementBeforeVertex) {
  std::string contents =
      "ply\nformat binary_little_endian 1.0\nelement face 5\n"
      "property list uchar int vertex_indices\n" +
      std::string("element vertex 1\n") + kXyzHeader + "end_header\n";
  RecordEncoder body("binary_little_endian");
  body.List("uchar", "int", {0, 1, 2});
  Status status = ErrorFor("faces.ply", contents + body.body());
  EXPECT_THAT(status.message(), AllOf(HasSubstr("faces.ply: byte"), HasSubstr("truncated"),
                                      HasSubstr("1 of 5 declared 'face' records")));
}

TEST_F(PlyErrorTest, FeatureOutOfRange) {
  std::string ascii = "ply\nformat ascii 1.0\nelement vertex 2\n" + std::string(kXyzHeader) +
                      "property uchar feature\nend_header\n1 2 3 2\n1 2 3 3\n";
  Status status = ErrorFor("feature.ply", ascii);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("feature.ply:10:"), HasSubstr("invalid feature value 3"),
                    HasSubstr("point index 1"), HasSubstr("0 flat, 1 crease, 2 corner")));

  std::string header = BinaryHeader(2, "property uchar feature\n");
  RecordEncoder body("binary_little_endian");
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 3; ++a) body.Scalar("float", a);
    body.Scalar("uchar", i == 0 ? 1 : 200);
  }
  status = ErrorFor("feature_bin.ply", header + body.body());
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("feature_bin.ply: byte " + std::to_string(header.size() + 13 + 12)),
                    HasSubstr("invalid feature value 200")));
}

TEST_F(PlyErrorTest, MalformedHeaderLines) {
  EXPECT_THAT(ErrorFor("count.ply", "ply\nformat ascii 1.0\nelement vertex -3\n").message(),
              AllOf(HasSubstr("count.ply:3:"), HasSubstr("malformed element"), HasSubstr("'-3'")));
  EXPECT_THAT(ErrorFor("kw.ply", "ply\nformat ascii 1.0\nvertex 3\n").message(),
              AllOf(HasSubstr("kw.ply:3:"), HasSubstr("unknown header line")));
  EXPECT_THAT(ErrorFor("version.ply", "ply\nformat ascii 2.0\n").message(),
              AllOf(HasSubstr("version.ply:2:"), HasSubstr("unsupported PLY version")));
  EXPECT_THAT(ErrorFor("xlist.ply",
                       "ply\nformat ascii 1.0\nelement vertex 1\n"
                       "property list uchar float x\nproperty float y\n"
                       "property float z\nend_header\n1 1 2 3\n")
                  .message(),
              AllOf(HasSubstr("xlist.ply:3:"), HasSubstr("'x'"), HasSubstr("is a list")));
}

TEST_F(PlyErrorTest, ErrorsAreSticky) {
  path_ = dir_.File("sticky.ply");
  WriteFile(path_, AsciiPly(3, "1 2 3\nx 2 3\n4 5 6\n"));
  ReadOptions options;
  options.chunk_points = 1;
  Result<std::unique_ptr<PointSource>> source = OpenPointFile(path_, options);
  ASSERT_TRUE(source.ok());
  EXPECT_TRUE((*source)->Next().ok());
  Result<PointBatch> second = (*source)->Next();
  ASSERT_FALSE(second.ok());
  Result<PointBatch> third = (*source)->Next();
  ASSERT_FALSE(third.ok());
  EXPECT_EQ(third.status().message(), second.status().message());
}

}  // namespace
}  // namespace pcm::testing
