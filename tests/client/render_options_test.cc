#include "client/render_options.h"

#include <gtest/gtest.h>

namespace pcm::client {
namespace {

TEST(ParseSizeTest, AcceptsWidthByHeight) {
  for (const char* text : {"800x600", "800X600", "800\u00d7600"}) {
    auto size = ParseSize(text);
    ASSERT_TRUE(size.ok()) << text << ": " << size.status().ToString();
    EXPECT_EQ(size->width, 800);
    EXPECT_EQ(size->height, 600);
  }
  auto largest = ParseSize("8192x1");
  ASSERT_TRUE(largest.ok());
  EXPECT_EQ(largest->width, kMaxImageSide);
}

TEST(ParseSizeTest, RefusesWithAReasonNamingTheFlag) {
  const std::pair<const char*, const char*> cases[] = {
      {"800", "expected WIDTHxHEIGHT"}, {"", "expected WIDTHxHEIGHT"},
      {"800x", "whole numbers"},        {"x600", "whole numbers"},
      {"-8x6", "whole numbers"},        {"8.5x6", "whole numbers"},
      {"80 0x600", "whole numbers"},    {"800x600x2", "whole numbers"},
      {"0x600", "at least 1 pixel"},    {"800x0", "at least 1 pixel"},
      {"8193x600", "at most 8192"},     {"99999999999999x600", "at most 8192"},
  };
  for (const auto& [text, reason] : cases) {
    const Status status = ParseSize(text).status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << "'" << text << "'";
    EXPECT_NE(status.message().find("--size '" + std::string(text) + "'"), std::string::npos)
        << status.message();
    EXPECT_NE(status.message().find(reason), std::string::npos) << status.message();
  }
}

TEST(ParseNamesTest, ViewsColoursAndUpAxes) {
  EXPECT_EQ(*ParseView("front"), View::kFront);
  EXPECT_EQ(*ParseView("SIDE"), View::kSide);
  EXPECT_EQ(*ParseView("top"), View::kTop);
  EXPECT_EQ(*ParseView("iso"), View::kIso);
  EXPECT_EQ(*ParseColorMode("feature"), ColorMode::kFeature);
  EXPECT_EQ(*ParseColorMode("Normal"), ColorMode::kNormal);
  EXPECT_EQ(*ParseColorMode("height"), ColorMode::kHeight);
  EXPECT_EQ(*ParseUpAxis("z"), UpAxis::kZ);
  EXPECT_EQ(*ParseUpAxis("Y"), UpAxis::kY);
  // Every name parses back from the core's own name for it.
  for (View v : {View::kFront, View::kSide, View::kTop, View::kIso}) {
    EXPECT_EQ(*ParseView(ViewName(v)), v);
  }
  for (ColorMode c : {ColorMode::kFeature, ColorMode::kNormal, ColorMode::kHeight}) {
    EXPECT_EQ(*ParseColorMode(ColorModeName(c)), c);
  }

  const Status view = ParseView("back").status();
  EXPECT_EQ(view.message(), "--view 'back': expected one of front, side, top, iso");
  const Status color = ParseColorMode("rgb").status();
  EXPECT_EQ(color.message(), "--color 'rgb': expected one of feature, normal, height");
  EXPECT_EQ(ParseUpAxis("x").status().code(), StatusCode::kInvalidArgument);
}

TEST(MakeRenderOptionsTest, DefaultsAndTheFirstBadFlag) {
  auto defaults = MakeRenderOptions(RenderFlags{});
  ASSERT_TRUE(defaults.ok()) << defaults.status().ToString();
  EXPECT_EQ(defaults->width, 800);
  EXPECT_EQ(defaults->height, 600);
  EXPECT_EQ(defaults->color, ColorMode::kFeature);
  EXPECT_EQ(defaults->view, View::kIso);
  EXPECT_EQ(defaults->up, UpAxis::kZ);

  RenderFlags flags;
  flags.size = "320x200";
  flags.view = "top";
  flags.color = "height";
  flags.up = "y";
  flags.threads = 2;
  auto options = MakeRenderOptions(flags);
  ASSERT_TRUE(options.ok());
  EXPECT_EQ(options->width, 320);
  EXPECT_EQ(options->height, 200);
  EXPECT_EQ(options->view, View::kTop);
  EXPECT_EQ(options->color, ColorMode::kHeight);
  EXPECT_EQ(options->up, UpAxis::kY);
  EXPECT_EQ(options->threads, 2);

  flags.view = "under";
  EXPECT_NE(MakeRenderOptions(flags).status().message().find("--view"), std::string::npos);
  flags.view = "iso";
  flags.threads = -1;
  EXPECT_NE(MakeRenderOptions(flags).status().message().find("--threads"), std::string::npos);
}

TEST(CaptionForTest, FileNameAndGroupedCount) {
  EXPECT_EQ(CaptionFor("/data/out/bunny_10.ply", 100'000), "bunny_10.ply (100,000 points)");
  EXPECT_EQ(CaptionFor("a.xyz", 1), "a.xyz (1 point)");
  EXPECT_EQ(CaptionFor("dir/", 1'234'567), "dir/ (1,234,567 points)");
}

}  // namespace
}  // namespace pcm::client
