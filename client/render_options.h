// `pcm render`'s flags, parsed into core RenderOptions with messages that name the flag and
// list what it accepts. No CLI11 here: commands.cc registers the flags as strings and calls
// MakeRenderOptions once they are parsed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/base/status.h"
#include "core/render/render.h"

namespace pcm::client {

struct PanelSize {
  int width = 0;
  int height = 0;
};

// "WxH" in pixels, e.g. "800x600" ('X' and "×" work too): two positive decimal integers of at
// most kMaxImageSide. INVALID_ARGUMENT otherwise, naming --size.
Result<PanelSize> ParseSize(std::string_view text);
// "front", "side", "top" or "iso" (any case). INVALID_ARGUMENT naming --view otherwise.
Result<View> ParseView(std::string_view text);
// "feature", "normal" or "height" (any case). INVALID_ARGUMENT naming --color otherwise.
Result<ColorMode> ParseColorMode(std::string_view text);
// "z" or "y" (any case). INVALID_ARGUMENT naming --up otherwise.
Result<UpAxis> ParseUpAxis(std::string_view text);

// The flags as typed, with the defaults `pcm render` shows in --help.
struct RenderFlags {
  std::string color = "feature";  // --color feature|normal|height
  std::string size = "800x600";   // --size WxH, of each panel (--side-by-side: n·W × H in all)
  std::string view = "iso";       // --view front|side|top|iso
  std::string up = "z";           // --up z|y: the model's up axis (the bundled bunny is y-up)
  int threads = 0;                // --threads, 0 = all cores
};

// All flags checked together; the first bad one is reported. The size limit for side by side
// images (n·W ≤ kMaxImageSide) is checked by RenderClouds, which knows n.
Result<RenderOptions> MakeRenderOptions(const RenderFlags& flags);

// A panel caption for a cloud read from `path`: the file name without its directory and the
// point count, e.g. "bunny_10.ply (100,000 points)".
std::string CaptionFor(const std::string& path, uint64_t points);

}  // namespace pcm::client
