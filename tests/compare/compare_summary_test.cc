// core/compare/compare_summary.h: the report as JSON and text.
#include "core/compare/compare_summary.h"

#include <cstdio>

#include <gtest/gtest.h>

#include "tests/compare/brute_force.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

TEST(CompareSummaryTest, IdenticalCloudsWriteNullPsnrAndTheRefinedTables) {
  const auto model = testing::SampleModel("fandisk.off", 20'000, 3);
  auto r = Compare(model.samples.points, model.samples.points, &model.mesh);
  ASSERT_TRUE(r.ok());
  const nlohmann::json j = nlohmann::json::parse(CompareJson(*r).dump());
  EXPECT_EQ(j["mode"], "refined");
  EXPECT_TRUE(j["psnr"]["d1"]["psnr_db"].is_null());
  EXPECT_TRUE(j["psnr"]["d2"]["psnr_db"].is_null());
  EXPECT_EQ(j["distances"]["normalised"]["chamfer"], 0.0);
  EXPECT_EQ(j["refined"]["feature_loss"]["crease"]["lost"], 0);
  EXPECT_EQ(j["refined"]["missed"]["corner"], 0);
  EXPECT_EQ(j["refined"]["total_rms"], 0.0);
  EXPECT_EQ(j["mesh"]["triangles"], model.mesh.faces.size());
  EXPECT_FALSE(j.contains("compact"));
  const std::string text = CompareText(*r);
  std::printf("%s", text.c_str());
  EXPECT_NE(text.find("D1 PSNR        inf"), std::string::npos);
  EXPECT_NE(text.find("Tables 13-14"), std::string::npos);
  EXPECT_NE(text.find("missed features  0 creases, 0 corners, 0 flat"), std::string::npos);
  EXPECT_NE(text.find("lost 0 crease, 0 corner, 0 flat"), std::string::npos);
}

TEST(CompareSummaryTest, CompactReportHasTheTable12Columns) {
  const auto points = testing::RandomPoints(3000, 95);
  PointBatch original = testing::Batch(points);
  PointBatch compact(Attributes{.normals = true, .features = true});
  for (size_t i = 0; i < points.size(); i += 10) {
    compact.Append(points[i], Vec3f::UnitZ(), static_cast<Feature>(i % 3));
  }
  auto r = Compare(original, compact, nullptr);
  ASSERT_TRUE(r.ok());
  const nlohmann::json j = CompareJson(*r);
  EXPECT_EQ(j["mode"], "compact");
  EXPECT_DOUBLE_EQ(j["compact"]["capacity"].get<double>(), 10.0);
  EXPECT_EQ(j["compact"]["cluster_size"], 10);
  for (const char* f : {"flat", "crease", "corner"}) {
    EXPECT_TRUE(j["compact"]["by_feature"].contains(f)) << f;
  }
  EXPECT_TRUE(j["psnr"]["d1"]["psnr_db"].is_number());
  EXPECT_FALSE(j.contains("mesh"));
  const std::string text = CompareText(*r);
  std::printf("%s", text.c_str());
  EXPECT_NE(text.find("Table 12"), std::string::npos);
  EXPECT_NE(text.find(" 10.00 %"), std::string::npos);
}

}  // namespace
}  // namespace pcm
