// Malformed PLY input: each case checks the code, the file name, the line or byte offset and a
// word naming the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "core/io/point_file.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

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
  // Finite as a double, beyond a float property's range: said so, not called infinite.
  status = ErrorFor("huge.ply", AsciiPly(1, "0 1e300 0\n"));
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("huge.ply:8:"), HasSubstr("out of range"), HasSubstr("'1e300'"),
                    HasSubstr("'y'"), HasSubstr("point index 0"), Not(HasSubstr("non-finite"))));
}

// How many times `needle` occurs in `text`.
size_t Occurrences(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// Finite coordinates whose offsets from the origin (the first point, rounded) leave float's
// range: refused as out of range, naming the value the file holds, not as "non-finite".
TEST_F(PlyErrorTest, CoordinatesBeyondFloatOffsetsAreOutOfRange) {
  constexpr float kMax = std::numeric_limits<float>::max();
  std::string header = BinaryHeader(3);
  Status status =
      ErrorFor("flt_max.ply", header + FloatRecords({{-kMax, 0, 0}, {-kMax, 1, 0}, {kMax, 0, 0}}));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("flt_max.ply: byte " + std::to_string(header.size() + 24)),
                    HasSubstr("point index 2"), HasSubstr("coordinate out of range"),
                    HasSubstr("x = 3.40282347e+38"), HasSubstr("origin"),
                    Not(HasSubstr("non-finite")), Not(HasSubstr("inf"))));

  const std::string doubles =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n";
  status = ErrorFor("e300.ply", doubles + "1e300 0 0\n-1e300 0 0\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("e300.ply:9:"), HasSubstr("point index 1"),
                                      HasSubstr("coordinate out of range"),
                                      HasSubstr("x = -1e+300"), Not(HasSubstr("non-finite"))));
  status = ErrorFor("e300.xyz", "1e300 0 0\n-1e300 0 0\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("e300.xyz:2:"), HasSubstr("point index 1"),
                                      HasSubstr("coordinate out of range")));

  // Doubles that large but close together are a cloud like any other, offsets from its origin.
  WriteFile(dir_.File("near.ply"), doubles + "1e300 0 0\n1e300 1 0\n");
  Vec3d origin;
  Result<PointBatch> near = ReadPointFile(dir_.File("near.ply"), {}, &origin);
  ASSERT_TRUE(near.ok()) << near.status().ToString();
  EXPECT_EQ(origin.x(), 1e300);
  EXPECT_EQ(near->positions()[1], Vec3f(0, 1, 0));
}

// A count the file's size cannot hold is refused when the file is opened, before anything is
// allocated for it (a header declaring 10^12 points used to end in std::bad_alloc).
TEST_F(PlyErrorTest, DeclaredCountsBeyondTheFileAreRefusedAtOpen) {
  auto open_error = [&](const std::string& name, const std::string& contents) {
    path_ = dir_.File(name);
    WriteFile(path_, contents);
    Result<std::unique_ptr<PointSource>> source = OpenPointFile(path_);
    return source.ok() ? Status::Ok() : source.status();
  };
  const std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n" +
      std::string(kXyzHeader) + "end_header\n";
  Status status = open_error("huge.ply", binary);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("huge.ply: byte " + std::to_string(binary.size()) + ": truncated"),
                    HasSubstr("0 of 1000000000000 declared points"), HasSubstr("'vertex'"),
                    HasSubstr("header line 3")));
  EXPECT_EQ(Occurrences(status.message(), "huge.ply"), 1u) << status.message();

  // Cut after 2 of 4 records: the same message the reader gives at the cut.
  status = open_error("cut.ply", BinaryHeader(4) + FloatRecords({{1, 2, 3}, {4, 5, 6}}) + "ab");
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("cut.ply: byte " + std::to_string(BinaryHeader(4).size() + 24)),
                    HasSubstr("truncated"), HasSubstr("2 of 4 declared points")));

  // A fixed-size element before `vertex`.
  status = open_error("faces.ply",
                      "ply\nformat binary_big_endian 1.0\nelement face 1000000000000\n"
                      "property int a\nelement vertex 1\n" +
                          std::string(kXyzHeader) + "end_header\n" + std::string(12, '\0'));
  EXPECT_THAT(status.message(), AllOf(HasSubstr("faces.ply: byte"), HasSubstr("truncated"),
                                      HasSubstr("1000000000000 declared 'face' records")));

  // Records with lists, and ascii ones: at least their counts, or 2 bytes a line.
  status =
      open_error("list.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 400000000\n" +
                                 std::string(kXyzHeader) +
                                 "property list uchar int n\nend_header\n" + std::string(26, '\0'));
  EXPECT_THAT(
      status.message(),
      AllOf(HasSubstr("list.ply: byte " + std::to_string(ReadFileBytes(path_).size()) +
                      ": truncated"),
            HasSubstr("400000000 declared points"), HasSubstr("records of at least 13 bytes"),
            HasSubstr("'vertex' on header line 3"), HasSubstr("26 bytes after the header")));
  status = open_error("ascii.ply", AsciiPly(1000000, "1 2 3\n"));
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("ascii.ply:3: truncated"), HasSubstr("'vertex' declares 1000000"),
                    HasSubstr("at least 2 bytes"), HasSubstr("6 bytes after the header")));
  // A few lines short is still found where the file ends, naming the line.
  status = ErrorFor("short.ply", AsciiPly(3, "1 2 3\n4 5 6\n"));
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("short.ply:9:"), HasSubstr("truncated"), HasSubstr("2 of 3")));
}

// The header's size is bounded (kMaxPlyHeaderBytes, 1 MiB), and parsing it is linear: tens of
// thousands of properties or elements parse at once (they took seconds: each name was compared
// with every one before it).
TEST_F(PlyErrorTest, LongHeadersParseInLinearTimeUpToTheirLimit) {
  auto name = [](size_t i) {
    std::string text = "a";
    for (; i > 0; i /= 26) text += static_cast<char>('a' + i % 26);
    return text;
  };
  constexpr size_t kMany = 50'000;
  std::string properties = BinaryHeader(1).substr(0, BinaryHeader(1).size() - 11);
  for (size_t i = 0; i < kMany; ++i) properties += "property char " + name(i) + "\n";
  properties += "end_header\n";
  ASSERT_LT(properties.size(), size_t{1} << 20);
  properties += FloatRecords({{1, 2, 3}}) + std::string(kMany, '\0');
  std::string elements = "ply\nformat ascii 1.0\n";
  for (size_t i = 0; i < kMany; ++i) elements += "element " + name(i) + " 0\n";
  elements += "element vertex 1\n" + std::string(kXyzHeader) + "end_header\n1 2 3\n";
  ASSERT_LT(elements.size(), size_t{1} << 20);
  for (const auto& [file, contents] :
       {std::pair{"properties.ply", properties}, std::pair{"elements.ply", elements}}) {
    WriteFile(dir_.File(file), contents);
    const auto start = std::chrono::steady_clock::now();
    Result<PointBatch> read = ReadPointFile(dir_.File(file));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(read->positions()[0], Vec3f(1, 2, 3));
    std::printf("%s: %zu header bytes parsed in %.3f s\n", file, contents.size(), seconds);
    EXPECT_LT(seconds, 1.0) << file;
  }

  std::string comments = "ply\nformat ascii 1.0\n";
  while (comments.size() <= (size_t{1} << 20))
    comments += "comment " + std::string(100, 'c') + "\n";
  Status status = ErrorFor("long.ply", comments + AsciiPly(1, "1 2 3\n").substr(21));
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("long.ply:"), HasSubstr("header longer than"),
                                      HasSubstr("1048576 bytes")));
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
  // Two records declared, as many bytes as two records with empty lists take (so the file passes
  // the size check at open): the second's list is cut.
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nproperty list uchar int n\nend_header\n";
  RecordEncoder body("binary_little_endian");
  for (int i = 0; i < 3; ++i) body.Scalar("float", i);
  body.List("uchar", "int", {1});
  for (int i = 0; i < 3; ++i) body.Scalar("float", i);
  body.Scalar("uchar", 5);  // 5 items announced, one present
  body.Scalar("int", 1);
  Status status = ErrorFor("list.ply", header + body.body());
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("list.ply: byte"), HasSubstr("truncated"), HasSubstr("1 of 2")));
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
