// Georeferenced coordinates: positions are float offsets from a double origin (core/io/origin.h),
// so a scan at x ≈ 500 000 m keeps its millimetres through reading and writing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/io/origin.h"
#include "core/io/point_file.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

// A 20 m patch of points 1 mm apart along a line, around (500 000.123, 4 500 000.456, 100.789).
std::vector<Vec3d> Survey() {
  std::vector<Vec3d> points;
  for (int i = 0; i < 20'000; ++i) {
    const double t = 0.001 * i;
    points.emplace_back(500'000.123 + t, 4'500'000.456 - 0.5 * t, 100.789 + 0.25 * t);
  }
  return points;
}

void ExpectWithin(const std::vector<Vec3d>& truth, const PointBatch& read, const Vec3d& origin,
                  double tolerance) {
  ASSERT_EQ(read.size(), truth.size());
  double worst = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const Vec3d absolute = origin + read.positions()[i].cast<double>();
    worst = std::max(worst, (absolute - truth[i]).cwiseAbs().maxCoeff());
  }
  std::printf("largest error %.3g\n", worst);
  EXPECT_LT(worst, tolerance);
}

TEST(GeoreferencedTest, OriginIsZeroForOrdinaryCoordinates) {
  EXPECT_EQ(OriginFor(Vec3d(1, -4095, 0.5)), Vec3d::Zero());
  EXPECT_EQ(OriginFor(Vec3d(500'000.6, -4'500'000.4, 99.7)), Vec3d(500'001, -4'500'000, 100));
  EXPECT_EQ(OriginFor(Vec3d(NAN, INFINITY, 0)), Vec3d::Zero());
}

TEST(GeoreferencedTest, XyzAndPlyKeepMillimetres) {
  const std::vector<Vec3d> truth = Survey();
  ScratchDir dir;
  std::string text;
  char line[96];
  for (const Vec3d& p : truth) {
    std::snprintf(line, sizeof line, "%.4f %.4f %.4f\n", p.x(), p.y(), p.z());
    text += line;
  }
  WriteFile(dir.File("survey.xyz"), text);

  Vec3d origin;
  Result<PointBatch> xyz = ReadPointFile(dir.File("survey.xyz"), {}, &origin);
  ASSERT_TRUE(xyz.ok()) << xyz.status().ToString();
  EXPECT_EQ(origin, Vec3d(500'000, 4'500'000, 101));
  ExpectWithin(truth, *xyz, origin, 1e-4);  // floats would be 3 cm and 25 cm off here
  // Reading it without taking the origin is refused, not silently shifted.
  EXPECT_EQ(ReadPointFile(dir.File("survey.xyz")).status().code(), StatusCode::kFailedPrecondition);

  // Written with the origin: double x y z, read back to the same offsets.
  PlyWriteOptions options{.attributes = {}, .comments = {}, .origin = origin};
  auto sink = OpenPlyWriter(dir.File("survey.ply"), options);
  ASSERT_TRUE(sink.ok()) << sink.status().ToString();
  ASSERT_TRUE((*sink)->Write(*xyz).ok());
  ASSERT_TRUE((*sink)->Commit().ok());
  EXPECT_NE(ReadFileBytes(dir.File("survey.ply")).find("property double x"), std::string::npos);
  Vec3d ply_origin;
  Result<PointBatch> ply = ReadPointFile(dir.File("survey.ply"), {}, &ply_origin);
  ASSERT_TRUE(ply.ok()) << ply.status().ToString();
  EXPECT_EQ(ply_origin, origin);
  ExpectWithin(truth, *ply, ply_origin, 1e-4);
  for (size_t i = 0; i < ply->size(); ++i) {
    ASSERT_EQ(ply->positions()[i], xyz->positions()[i]) << "point " << i;
  }
}

}  // namespace
}  // namespace pcm::testing
