// `pcm render`: a depth-buffered point splat renderer, so people can see what simplification
// kept and what refinement made.
//
//   std::vector<const PointBatch*> clouds = {&original, &compact, &refined};
//   std::vector<std::string> captions = {"original", "compact 10 %", "refined"};
//   PCM_ASSIGN_OR_RETURN(Image image, RenderClouds(clouds, captions, options));
//   PCM_RETURN_IF_ERROR(WritePng(image, "bunny.png"));  // core/render/png.h
//
// Every cloud gets a panel of options.width × options.height pixels, left to right, all seen by
// one orthographic camera fitted to the union of the clouds, so the panels compare like for like.
// Each point is a disc sized from the local point density (a 10 % compact cloud still looks like
// a surface, just coarser) and kept where it is nearest the viewer. The output depends only on
// the inputs and the options.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/render/camera.h"
#include "core/render/image.h"

namespace pcm {

// How points are coloured.
//   kFeature: the feature palette of shading.h (flat grey, orange crease, blue corner); clouds
//             without feature tags are all flat grey. Crease and corner splats are drawn one
//             point spacing nearer the viewer than they are, so flat neighbours do not hide them.
//   kNormal:  the normal as RGB ((n + 1) / 2, world frame), unshaded. Every cloud needs normals.
//   kHeight:  a viridis-like ramp over the up axis, from the lowest to the highest point of all
//             clouds together.
enum class ColorMode : uint8_t { kFeature = 0, kNormal = 1, kHeight = 2 };
const char* ColorModeName(ColorMode mode);  // "feature", "normal", "height"

// The largest image side in pixels. Memory at peak is about 11 bytes a pixel (3 for the image,
// 8 for the depth buffer of one panel) plus 20 bytes a point: 8192² pixels take 0.7 GiB.
inline constexpr int kMaxImageSide = 8192;

struct RenderOptions {
  // Size of ONE panel in pixels (default 800 × 600); n clouds make an n·width × height image.
  // Each side of the whole image must lie in [1, kMaxImageSide].
  int width = 800;
  int height = 600;
  ColorMode color = ColorMode::kFeature;
  View view = View::kIso;
  UpAxis up = UpAxis::kZ;
  // Lambert-shade feature and height colours with the points' normals, or cue depth (farther is
  // darker) for clouds without normals. kNormal is never shaded.
  bool shade = true;
  Rgb background{255, 255, 255};
  Rgb caption_color{40, 40, 40};
  // Splat radius = splat_scale × the local point spacing (EstimateSpacing in splat.h), in pixels
  // clamped to [1, max_splat_radius] (1 px, so a cloud denser than the pixels leaves no holes).
  // Discs of radius k × spacing leave e^(-πk²) of a uniformly random sample's surface uncovered:
  // 0.5 % at the default 1.3, 4 % at 1; larger closes more holes and blurs more detail.
  // Must be positive.
  float splat_scale = 1.3f;
  // In pixels; must be in [1, 64]. Default 16: sparser clouds show as separate discs.
  float max_splat_radius = 16;
  // Empty border around the clouds, as a share of the panel's smaller side; in [0, 0.4).
  float margin = 0.04f;
  // Worker threads (a TBB arena of this size); 0 = all cores. The image does not depend on it.
  int threads = 0;
};

// Renders `clouds` side by side, one panel each, left to right. `captions` is empty (no
// captions) or has one entry per cloud, drawn centred in a strip at the top of its panel in the
// built-in font (font.h; scaled with the panel, truncated with ".." when too long); an empty
// caption leaves its strip blank. Fails with INVALID_ARGUMENT for no clouds, a null or empty
// cloud (or one without a finite point), a caption count that does not match, normals missing
// for kNormal, or options out of range; with RESOURCE_EXHAUSTED when the image would exceed
// kMaxImageSide. O(points + pixels), in parallel on options.threads threads.
Result<Image> RenderClouds(std::span<const PointBatch* const> clouds,
                           std::span<const std::string> captions, const RenderOptions& options);

// One cloud, no caption: RenderClouds({&cloud}, {}, options).
Result<Image> RenderCloud(const PointBatch& cloud, const RenderOptions& options);

}  // namespace pcm
