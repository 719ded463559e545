#include "core/render/png.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/render/png_read.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

// Every pixel different, so a swapped channel, row or column shows.
Image Gradient(int width, int height) {
  Image image(width, height, Rgb{});
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.set(x, y, Rgb{uint8_t(x * 7), uint8_t(y * 13), uint8_t((x + y) * 3 + 1)});
    }
  }
  return image;
}

TEST(PngTest, WrittenFileDecodesToTheSamePixels) {
  testing::ScratchDir dir;
  const Image image = Gradient(37, 23);
  const std::string path = dir.File("g.png");
  ASSERT_TRUE(WritePng(image, path).ok());
  EXPECT_EQ(dir.EntryCount(), 1u);  // no temporary file left
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::others_read);
  auto decoded = testing::ReadPng(path);
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->width(), 37);
  ASSERT_EQ(decoded->height(), 23);
  EXPECT_TRUE(std::equal(image.pixels().begin(), image.pixels().end(), decoded->pixels().begin()));
}

TEST(PngTest, EncodedBytesAreThePngFile) {
  testing::ScratchDir dir;
  const Image image = Gradient(300, 200);  // incompressible enough to outgrow the first buffer
  auto bytes = EncodePng(image);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  EXPECT_EQ(bytes->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  ASSERT_TRUE(WritePng(image, dir.File("a.png")).ok());
  EXPECT_EQ(testing::ReadFileBytes(dir.File("a.png")), *bytes);
}

TEST(PngTest, ReplacesAnExistingFile) {
  testing::ScratchDir dir;
  const std::string path = dir.File("old.png");
  testing::WriteFile(path, "not a png");
  ASSERT_TRUE(WritePng(Gradient(4, 4), path).ok());
  EXPECT_TRUE(testing::ReadPng(path).ok());
  EXPECT_EQ(dir.EntryCount(), 1u);
}

TEST(PngTest, EmptyImageIsRefused) {
  EXPECT_EQ(EncodePng(Image()).status().code(), StatusCode::kInvalidArgument);
  testing::ScratchDir dir;
  EXPECT_EQ(WritePng(Image(0, 5, Rgb{}), dir.File("e.png")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(dir.EntryCount(), 0u);
}

TEST(PngTest, MissingDirectoryFailsWithThePath) {
  testing::ScratchDir dir;
  const std::string path = dir.File("no/such/dir/x.png");
  const Status status = WritePng(Gradient(2, 2), path);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  EXPECT_EQ(dir.EntryCount(), 0u);
}

TEST(PngTest, PathThatIsADirectoryLeavesNothingBehind) {
  testing::ScratchDir dir;
  const std::string path = dir.File("sub");
  std::filesystem::create_directory(path);
  testing::WriteFile(dir.File("sub/keep"), "x");
  const Status status = WritePng(Gradient(2, 2), path);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("cannot rename"), std::string::npos) << status.message();
  EXPECT_EQ(dir.EntryCount(), 1u);  // just "sub", no temporary file
  EXPECT_EQ(testing::ReadFileBytes(dir.File("sub/keep")), "x");
}

}  // namespace
}  // namespace pcm
