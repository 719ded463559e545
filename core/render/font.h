// A tiny built-in bitmap font for captions, so rendering needs no font library or font file.
// Glyphs are 5 × 8 font pixels: rows 0–6 hold capitals, digits and the x-height body, row 7 the
// descenders (g, j, p, q, y, comma, underscore). Printable ASCII letters, digits and
//   space % . , - _ | ( ) [ ] : ; / + = ? ! # ' * < >
// have glyphs; any other byte is drawn as '?'.
#pragma once

#include <string_view>

#include "core/render/image.h"

namespace pcm {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 8;
inline constexpr int kGlyphAdvance = 6;  // one font pixel between characters

// Whether `c` has its own glyph (else it is drawn as '?').
bool HasGlyph(char c);

// Width in pixels of `text` drawn at `scale` (REQUIRES: scale >= 1), without the gap after the
// last character; 0 for an empty text.
int TextWidth(std::string_view text, int scale);
inline int TextHeight(int scale) { return kGlyphHeight * scale; }

// Draws `text` with the top-left corner of its first glyph at pixel (x, y); every font pixel is a
// scale × scale block. Pixels outside the image are clipped. REQUIRES: scale >= 1.
void DrawText(Image& image, int x, int y, std::string_view text, int scale, Rgb color);

}  // namespace pcm
