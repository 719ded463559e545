#include "core/render/render.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <limits>

#include "core/base/random.h"
#include "core/render/png.h"
#include "core/render/shading.h"
#include "tests/render/png_read.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

constexpr Rgb kWhite{255, 255, 255};

// n random points in the box [x0, x1] × [y0, y1] × [z0, z1], normals +/-Y alternating
// (unoriented, as a scanner's may be).
PointBatch RandomSlab(size_t n, Vec3f lo, Vec3f hi, uint64_t seed) {
  Rng rng(seed);
  PointBatch cloud(Attributes{.normals = true});
  for (size_t i = 0; i < n; ++i) {
    Vec3f p;
    for (int a = 0; a < 3; ++a) p[a] = lo[a] + float(rng.Uniform()) * (hi[a] - lo[a]);
    cloud.Append(p, Vec3f(0, i % 2 ? 1.0f : -1.0f, 0));
  }
  return cloud;
}

// Every other point of `cloud` but one in `keep_every`, with all its attributes.
PointBatch Subsample(const PointBatch& cloud, size_t keep_every) {
  PointBatch out(cloud.attributes());
  for (size_t i = 0; i < cloud.size(); i += keep_every) out.AppendFrom(cloud, i);
  return out;
}

Image RenderOrDie(std::span<const PointBatch* const> clouds, std::span<const std::string> captions,
                  const RenderOptions& options) {
  auto image = RenderClouds(clouds, captions, options);
  EXPECT_TRUE(image.ok()) << image.status().ToString();
  return image.ok() ? std::move(image).value() : Image();
}

TEST(RenderTest, PngHasTheSizeAndTheCloudFillsItsProjectedBoxOnly) {
  // A slab 2 wide (x) and 1 high (z), seen from the front: in a 400 × 300 panel with a 10 %
  // margin (30 px) the free area is 340 × 240, so 170 px a unit: x in [30, 370], y in [65, 235].
  const PointBatch cloud = RandomSlab(200'000, Vec3f(0, 0, 0), Vec3f(2, 0.05f, 1), 3);
  RenderOptions options;
  options.width = 400;
  options.height = 300;
  options.view = View::kFront;
  options.margin = 0.1f;
  auto rendered = RenderCloud(cloud, options);
  ASSERT_TRUE(rendered.ok()) << rendered.status().ToString();
  testing::ScratchDir dir;
  ASSERT_TRUE(WritePng(*rendered, dir.File("slab.png")).ok());
  auto image = testing::ReadPng(dir.File("slab.png"));
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_EQ(image->width(), 400);
  ASSERT_EQ(image->height(), 300);
  // Splats may reach past the points by their radius (about 1.5 px here).
  constexpr int kSlack = 3;
  for (int y = 0; y < 300; ++y) {
    for (int x = 0; x < 400; ++x) {
      const bool inside =
          x >= 30 - kSlack && x < 370 + kSlack && y >= 65 - kSlack && y < 235 + kSlack;
      if (!inside) {
        ASSERT_EQ(image->at(x, y), kWhite) << "at " << x << "," << y;
      }
    }
  }
  const int box = 340 * 170;
  EXPECT_GE(testing::CountNot(*image, kWhite, 30, 65, 370, 235), 0.97 * box);
}

TEST(RenderTest, TopViewOfACloudOffCentreUsesTheUnionBox) {
  // Two clouds side by side share one camera: the one at x in [0, 1] stays in the left part of
  // its panel, the one at x in [3, 4] in the right part of its own.
  const PointBatch left = RandomSlab(20'000, Vec3f(0, 0, 0), Vec3f(1, 1, 0.01f), 1);
  const PointBatch right = RandomSlab(20'000, Vec3f(3, 0, 0), Vec3f(4, 1, 0.01f), 2);
  const PointBatch* clouds[] = {&left, &right};
  RenderOptions options;
  options.width = 200;
  options.height = 100;
  options.view = View::kTop;
  options.margin = 0;
  const Image image = RenderOrDie(clouds, {}, options);
  ASSERT_EQ(image.width(), 400);
  // 4 units into 200 px: 50 px a unit; x in [0, 1] is pixels [0, 50) of each panel.
  EXPECT_EQ(testing::CountNot(image, kWhite, 53, 0, 200, 100), 0);
  EXPECT_GT(testing::CountNot(image, kWhite, 0, 25, 50, 75), 0.95 * 50 * 50);
  EXPECT_EQ(testing::CountNot(image, kWhite, 200, 0, 347, 100), 0);
  EXPECT_GT(testing::CountNot(image, kWhite, 350, 25, 400, 75), 0.95 * 50 * 50);
}

class BunnyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dense_ = new PointBatch(testing::SampleModel("bunny.off", 200'000, 7).samples.points.Clone());
    compact_ = new PointBatch(Subsample(*dense_, 10));
  }
  static void TearDownTestSuite() {
    delete dense_;
    delete compact_;
  }
  static RenderOptions Options() {
    RenderOptions options;
    options.width = 320;
    options.height = 320;
    options.up = UpAxis::kY;
    return options;
  }
  static inline PointBatch* dense_ = nullptr;
  static inline PointBatch* compact_ = nullptr;
};

TEST_F(BunnyTest, CoverageIsPlausibleAndACompactCloudStillLooksLikeASurface) {
  const Image dense = *RenderCloud(*dense_, Options());
  const Image compact = *RenderCloud(*compact_, Options());
  const double total = 320.0 * 320.0;
  const double dense_share = testing::CountNot(dense, kWhite, 0, 0, 320, 320) / total;
  const double compact_share = testing::CountNot(compact, kWhite, 0, 0, 320, 320) / total;
  std::printf("bunny iso coverage: dense %.3f, 10 %% %.3f\n", dense_share, compact_share);
  // Measured: dense 0.350, compact 0.374.
  EXPECT_GT(dense_share, 0.30);
  EXPECT_LT(dense_share, 0.60);
  EXPECT_NEAR(compact_share / dense_share, 1.0, 0.08);
}

TEST_F(BunnyTest, SideBySidePanelsShareTheCameraAndCarryCaptions) {
  const PointBatch* clouds[] = {dense_, compact_, dense_};
  const std::string captions[] = {"original", "compact 10 %", "original"};
  const RenderOptions options = Options();
  const Image image = RenderOrDie(clouds, captions, options);
  ASSERT_EQ(image.width(), 3 * 320);
  ASSERT_EQ(image.height(), 320);
  for (int panel = 0; panel < 3; ++panel) {
    SCOPED_TRACE("panel " + std::to_string(panel));
    const int x0 = panel * 320;
    EXPECT_GT(testing::CountNot(image, kWhite, x0, 40, x0 + 320, 320), 0.25 * 320 * 280);
    int caption = 0;  // caption pixels in the top strip
    for (int y = 0; y < 24; ++y) {
      for (int x = x0; x < x0 + 320; ++x) caption += image.at(x, y) == options.caption_color;
    }
    EXPECT_GT(caption, 60);
  }
  // The same cloud with the same caption renders the same panel.
  for (int y = 0; y < 320; ++y) {
    for (int x = 0; x < 320; ++x) ASSERT_EQ(image.at(x, y), image.at(x + 640, y)) << x << "," << y;
  }
}

TEST_F(BunnyTest, EveryViewAndColourModeDrawsAndIsDeterministic) {
  for (View view : {View::kFront, View::kSide, View::kTop, View::kIso}) {
    for (ColorMode color : {ColorMode::kFeature, ColorMode::kNormal, ColorMode::kHeight}) {
      SCOPED_TRACE(std::string(ViewName(view)) + " " + ColorModeName(color));
      RenderOptions options = Options();
      options.width = options.height = 96;
      options.view = view;
      options.color = color;
      const Image a = *RenderCloud(*compact_, options), b = *RenderCloud(*compact_, options);
      EXPECT_TRUE(std::equal(a.pixels().begin(), a.pixels().end(), b.pixels().begin()));
      EXPECT_GT(testing::CountNot(a, kWhite, 0, 0, 96, 96), 0.15 * 96 * 96);
    }
  }
}

TEST_F(BunnyTest, ThreadCountDoesNotChangeTheImage) {
  RenderOptions options = Options();
  options.threads = 1;
  const Image one = *RenderCloud(*dense_, options);
  options.threads = 2;
  const Image two = *RenderCloud(*dense_, options);
  EXPECT_TRUE(std::equal(one.pixels().begin(), one.pixels().end(), two.pixels().begin()));
}

TEST_F(BunnyTest, OneMillionPointsRender) {
  const PointBatch big = testing::SampleModel("bunny.off", 1'000'000, 9).samples.points.Clone();
  RenderOptions options = Options();
  options.width = 1024;
  options.height = 1024;
  const auto start = std::chrono::steady_clock::now();
  auto image = RenderCloud(big, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->width(), 1024);
  // The time is printed for people; tests/bench measures speed (0.10 s on 2 idle cores).
  std::printf("1 M points at 1024 x 1024: %.3f s\n", seconds);
}

TEST(RenderColourTest, FeaturePaletteWithoutShadingAndHeightRamp) {
  // Three patches in a plane facing the front camera: flat, crease and corner tags.
  PointBatch cloud(Attributes{.normals = true, .features = true});
  Rng rng(4);
  for (int i = 0; i < 30'000; ++i) {
    const int patch = i % 3;
    const Vec3f p(float(patch) + float(rng.Uniform()), 0, float(rng.Uniform()));
    cloud.Append(p, Vec3f(0, -1, 0), Feature(patch));
  }
  RenderOptions options;
  options.width = 300;
  options.height = 100;
  options.view = View::kFront;
  options.margin = 0;
  options.shade = false;
  const Image image = *RenderCloud(cloud, options);
  EXPECT_EQ(image.at(50, 50), kFlatColor);
  EXPECT_EQ(image.at(150, 50), kCreaseColor);
  EXPECT_EQ(image.at(250, 50), kCornerColor);
  options.color = ColorMode::kHeight;
  const Image height = *RenderCloud(cloud, options);
  EXPECT_GT(height.at(150, 5).g, 200);  // the top is yellow
  EXPECT_LT(height.at(150, 95).g, 40);  // the bottom violet
  // Clouds without feature tags are flat grey; without normals they are depth-cued, not lit.
  PointBatch plain;
  for (size_t i = 0; i < cloud.size(); ++i) plain.Append(cloud.positions()[i]);
  options.color = ColorMode::kFeature;
  EXPECT_EQ(RenderCloud(plain, options)->at(150, 50), kFlatColor);
}

TEST(RenderErrorTest, BadInputIsRefusedWithAReason) {
  const PointBatch cloud = RandomSlab(100, Vec3f(0, 0, 0), Vec3f(1, 1, 1), 1);
  PointBatch plain;
  plain.Append(Vec3f(0, 0, 0));
  plain.Append(Vec3f(1, 1, 1));
  const PointBatch empty;
  RenderOptions options;
  auto code = [&](std::span<const PointBatch* const> clouds, std::span<const std::string> captions,
                  const RenderOptions& o) { return RenderClouds(clouds, captions, o).status(); };
  const PointBatch* one[] = {&cloud};
  const PointBatch* with_empty[] = {&cloud, &empty};
  const PointBatch* with_null[] = {&cloud, nullptr};
  const std::string two_captions[] = {"a", "b"};

  EXPECT_EQ(code({}, {}, options).code(), StatusCode::kInvalidArgument);
  const Status empty_status = code(with_empty, two_captions, options);
  EXPECT_EQ(empty_status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty_status.message().find("cloud 2 ('b') has no points"), std::string::npos)
      << empty_status.message();
  EXPECT_EQ(code(with_null, {}, options).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(one, two_captions, options).code(), StatusCode::kInvalidArgument);

  PointBatch nan_cloud;
  nan_cloud.Append(Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  EXPECT_EQ(RenderCloud(nan_cloud, options).status().code(), StatusCode::kInvalidArgument);

  RenderOptions normal = options;
  normal.color = ColorMode::kNormal;
  const Status no_normals = RenderCloud(plain, normal).status();
  EXPECT_NE(no_normals.message().find("no normals"), std::string::npos) << no_normals.message();

  RenderOptions zero = options;
  zero.width = 0;
  EXPECT_EQ(RenderCloud(cloud, zero).status().code(), StatusCode::kInvalidArgument);
  zero = options;
  zero.height = -5;
  EXPECT_EQ(RenderCloud(cloud, zero).status().code(), StatusCode::kInvalidArgument);

  RenderOptions huge = options;
  huge.width = kMaxImageSide + 1;
  EXPECT_EQ(RenderCloud(cloud, huge).status().code(), StatusCode::kResourceExhausted);
  huge.width = 3000;  // three panels: 9000 px wide
  const PointBatch* three[] = {&cloud, &cloud, &cloud};
  const Status wide = code(three, {}, huge);
  EXPECT_EQ(wide.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(wide.message().find("9000x600"), std::string::npos) << wide.message();

  RenderOptions bad = options;
  bad.splat_scale = 0;
  EXPECT_EQ(RenderCloud(cloud, bad).status().code(), StatusCode::kInvalidArgument);
  bad = options;
  bad.margin = 0.5f;
  EXPECT_EQ(RenderCloud(cloud, bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(RenderEdgeTest, TinyImagesAndSinglePointsRender) {
  PointBatch point;
  point.Append(Vec3f(1, 2, 3));
  RenderOptions options;
  options.width = 1;
  options.height = 1;
  auto image = RenderCloud(point, options);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_NE(image->at(0, 0), kWhite);
  // A caption that cannot fit is dropped or truncated, never drawn outside its panel.
  options.width = 40;
  options.height = 40;
  const PointBatch* clouds[] = {&point, &point};
  const std::string captions[] = {"a very long caption that cannot fit", ""};
  auto captioned = RenderClouds(clouds, captions, options);
  ASSERT_TRUE(captioned.ok());
  EXPECT_EQ(testing::CountNot(*captioned, kWhite, 40, 0, 80, 15), 0);  // empty caption
}

}  // namespace
}  // namespace pcm
