// OpenPointFile's format detection and the bundled real models.
#include "core/io/point_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

Result<std::string> FormatOf(const std::string& path, PointFormat format = PointFormat::kAuto) {
  ReadOptions options;
  options.format = format;
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSource> source, OpenPointFile(path, options));
  return source->info().format;
}

TEST(PointFileTest, DetectsByMagicBeforeExtension) {
  ScratchDir dir;
  const std::string kPly =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n";
  WriteFile(dir.File("ply_named.xyz"), kPly);
  WriteFile(dir.File("off_named.txt"), "OFF\n1 0 0\n1 2 3\n");
  WriteFile(dir.File("noff.dat"), "NOFF\n1 0 0\n1 2 3 0 0 1\n");
  WriteFile(dir.File("points.CSV"), "1,2,3\n");
  WriteFile(dir.File("points.pts"), "1 2 3\n");
  EXPECT_EQ(FormatOf(dir.File("ply_named.xyz")).value(), "ply ascii");
  EXPECT_EQ(FormatOf(dir.File("off_named.txt")).value(), "off");
  EXPECT_EQ(FormatOf(dir.File("noff.dat")).value(), "off");
  EXPECT_EQ(FormatOf(dir.File("points.CSV")).value(), "xyz");
  EXPECT_EQ(FormatOf(dir.File("points.pts")).value(), "xyz");
  // An explicit format wins over the magic.
  Result<std::string> forced = FormatOf(dir.File("ply_named.xyz"), PointFormat::kXyz);
  EXPECT_THAT(forced.status().message(), HasSubstr("ply_named.xyz:1:"));
}

TEST(PointFileTest, ExtensionDecidesWithoutMagic) {
  ScratchDir dir;
  WriteFile(dir.File("bad.ply"), "PLY\n");
  WriteFile(dir.File("bad.off"), "0FF\n");
  WriteFile(dir.File("cloud.las"), "1 2 3\n");
  EXPECT_THAT(FormatOf(dir.File("bad.ply")).status().message(),
              AllOf(HasSubstr("bad.ply:1:"), HasSubstr("bad magic")));
  EXPECT_THAT(FormatOf(dir.File("bad.off")).status().message(),
              AllOf(HasSubstr("bad.off:1:"), HasSubstr("bad magic")));
  Result<std::string> unknown = FormatOf(dir.File("cloud.las"));
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(unknown.status().message(),
              AllOf(HasSubstr("cloud.las"), HasSubstr("unknown format"), HasSubstr("'.las'")));
}

TEST(PointFileTest, MissingFileAndDirectory) {
  ScratchDir dir;
  Result<PointBatch> missing = ReadPointFile(dir.File("none.xyz"));
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("none.xyz"));
  Result<PointBatch> directory = ReadPointFile(dir.path().string());
  EXPECT_FALSE(directory.ok());
  EXPECT_THAT(directory.status().message(), HasSubstr(dir.path().string()));
}

TEST(PointFileTest, BundledBuilding) {
  Result<std::unique_ptr<PointSource>> source = OpenPointFile(DataPath("building.ply"));
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->info().format, "ply ascii");
  EXPECT_EQ((*source)->info().point_count, 100'000u);
  EXPECT_TRUE((*source)->info().attributes.normals);
  EXPECT_EQ((*source)->info().comments,
            std::vector<std::string>{"saved by liangliang.nan@gmail.com"});
  Result<PointBatch> building = ReadPointFile(DataPath("building.ply"));
  ASSERT_TRUE(building.ok()) << building.status().ToString();
  EXPECT_EQ(building->size(), 100'000u);
  EXPECT_EQ(building->positions()[0], Vec3f(8.19821f, -21.7553f, 7.88123f));
  EXPECT_EQ(building->normals()[3], Vec3f(0.0214952f, 0.999419f, 0.0264638f));
}

TEST(PointFileTest, BundledKittenAndMeshesAsClouds) {
  Result<PointBatch> kitten = ReadPointFile(DataPath("kitten.xyz"));
  ASSERT_TRUE(kitten.ok()) << kitten.status().ToString();
  EXPECT_EQ(kitten->size(), 5'210u);
  EXPECT_TRUE(kitten->has_normals());
  EXPECT_EQ(kitten->normals()[0], Vec3f(0.340472f, 0.937712f, -0.0690972f));

  Result<PointBatch> bunny = ReadPointFile(DataPath("bunny.off"));
  ASSERT_TRUE(bunny.ok()) << bunny.status().ToString();
  EXPECT_EQ(bunny->size(), 37'706u);
  EXPECT_FALSE(bunny->has_normals());
  EXPECT_EQ(bunny->positions()[0], Vec3f(-0.167662f, -0.411917f, -0.0732205f));

  Result<PointBatch> fandisk = ReadPointFile(DataPath("fandisk.off"));
  ASSERT_TRUE(fandisk.ok()) << fandisk.status().ToString();
  EXPECT_EQ(fandisk->size(), 6'475u);
}

}  // namespace
}  // namespace pcm::testing
