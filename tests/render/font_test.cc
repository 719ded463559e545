#include "core/render/font.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace pcm {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kInk{0, 0, 0};

// The glyph of `c` at scale 1 as a string of '#' and '.', rows joined by '|'.
std::string Bitmap(char c) {
  Image image(kGlyphWidth, kGlyphHeight, kWhite);
  DrawText(image, 0, 0, std::string(1, c), 1, kInk);
  std::string out;
  for (int y = 0; y < kGlyphHeight; ++y) {
    if (y > 0) out += '|';
    for (int x = 0; x < kGlyphWidth; ++x) out += image.at(x, y) == kInk ? '#' : '.';
  }
  return out;
}

TEST(FontTest, HasEveryCharacterACaptionNeeds) {
  std::string needed = " %.-_|()";
  for (char c = 'a'; c <= 'z'; ++c) needed += c;
  for (char c = 'A'; c <= 'Z'; ++c) needed += c;
  for (char c = '0'; c <= '9'; ++c) needed += c;
  for (char c : needed) EXPECT_TRUE(HasGlyph(c)) << "'" << c << "'";
  EXPECT_FALSE(HasGlyph('\t'));
  EXPECT_FALSE(HasGlyph(char(0xc3)));  // UTF-8 lead byte
}

TEST(FontTest, GlyphsAreDistinctAndOnlySpaceIsBlank) {
  std::set<std::string> seen;
  const std::string blank = Bitmap(' ');
  for (int c = 32; c < 127; ++c) {
    if (!HasGlyph(char(c))) continue;
    const std::string bitmap = Bitmap(char(c));
    EXPECT_TRUE(seen.insert(bitmap).second) << "'" << char(c) << "' repeats another glyph";
    if (c != ' ') {
      EXPECT_NE(bitmap, blank) << "'" << char(c) << "'";
    }
  }
  EXPECT_EQ(Bitmap('I'), ".###.|..#..|..#..|..#..|..#..|..#..|.###.|.....");
  EXPECT_EQ(Bitmap('_'), ".....|.....|.....|.....|.....|.....|.....|#####");
}

TEST(FontTest, UnknownCharactersDrawAsQuestionMarks) {
  EXPECT_EQ(Bitmap('~'), Bitmap('?'));
  EXPECT_EQ(Bitmap('\n'), Bitmap('?'));
}

TEST(FontTest, TextStaysInItsBoxAtEveryScale) {
  const std::string text = "bunny 10% (x_y|z)";
  for (int scale = 1; scale <= 3; ++scale) {
    const int w = TextWidth(text, scale), h = TextHeight(scale);
    EXPECT_EQ(w, (int(text.size()) * 6 - 1) * scale);
    Image image(w + 20, h + 20, kWhite);
    DrawText(image, 10, 10, text, scale, kInk);
    int inside = 0;
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        if (image.at(x, y) != kInk) continue;
        ASSERT_TRUE(x >= 10 && x < 10 + w && y >= 10 && y < 10 + h) << x << "," << y;
        ++inside;
      }
    }
    EXPECT_GT(inside, 40 * scale * scale);
  }
  EXPECT_EQ(TextWidth("", 2), 0);
}

TEST(FontTest, DrawingIsClippedAtTheImageEdges) {
  Image image(8, 4, kWhite);
  DrawText(image, -3, -2, "WWWW", 2, kInk);  // must not write outside the image
  int ink = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) ink += image.at(x, y) == kInk;
  }
  EXPECT_GT(ink, 0);
}

}  // namespace
}  // namespace pcm
