#include "core/render/render.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/render/font.h"
#include "core/render/shading.h"
#include "core/render/splat.h"

namespace pcm {

namespace {

// Even splats of clouds much denser than the pixels reach the 4 neighbouring pixel centres, so
// that the back of a surface does not show through the pixels no front point happens to hit.
constexpr float kMinSplatRadius = 1.0f;

// Where things go in a panel, in panel pixels.
struct PanelLayout {
  int caption_scale = 0;  // 0: no caption strip
  int caption_strip = 0;  // height of the strip at the top
  Viewport viewport;      // where the clouds are fitted
};

// What every panel shares.
struct Scene {
  OrthoCamera camera;
  float height_min = 0;  // along the up axis, over all clouds
  float height_max = 0;
};

std::string CloudName(size_t i, std::span<const std::string> captions) {
  std::string name = "cloud " + std::to_string(i + 1);
  if (i < captions.size() && !captions[i].empty()) name += " ('" + captions[i] + "')";
  return name;
}

Status ValidateOptions(const RenderOptions& options, size_t panels) {
  if (options.width < 1 || options.height < 1) {
    return InvalidArgumentError("render size " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) +
                                ": width and height must be at least 1 pixel");
  }
  const uint64_t image_width = uint64_t(options.width) * panels;
  if (image_width > uint64_t(kMaxImageSide) || options.height > kMaxImageSide) {
    return ResourceExhaustedError(
        "image of " + std::to_string(panels) + " panel(s) of " + std::to_string(options.width) +
        "x" + std::to_string(options.height) + " is " + std::to_string(image_width) + "x" +
        std::to_string(options.height) + " pixels; each side may be at most " +
        std::to_string(kMaxImageSide));
  }
  if (!(options.splat_scale > 0) || !std::isfinite(options.splat_scale)) {
    return InvalidArgumentError("splat scale " + std::to_string(options.splat_scale) +
                                " must be positive");
  }
  if (!(options.max_splat_radius >= 1 && options.max_splat_radius <= 64)) {
    return InvalidArgumentError("max splat radius " + std::to_string(options.max_splat_radius) +
                                " must be in [1, 64] pixels");
  }
  if (options.threads < 0) {
    return InvalidArgumentError("threads " + std::to_string(options.threads) +
                                " must be 0 (all cores) or positive");
  }
  if (!(options.margin >= 0 && options.margin < 0.4f)) {
    return InvalidArgumentError("margin " + std::to_string(options.margin) +
                                " must be in [0, 0.4)");
  }
  return Status::Ok();
}

Status ValidateClouds(std::span<const PointBatch* const> clouds,
                      std::span<const std::string> captions, const RenderOptions& options) {
  if (clouds.empty()) return InvalidArgumentError("no cloud to render");
  if (!captions.empty() && captions.size() != clouds.size()) {
    return InvalidArgumentError(std::to_string(captions.size()) + " captions for " +
                                std::to_string(clouds.size()) +
                                " clouds (give one per cloud, or none)");
  }
  for (size_t i = 0; i < clouds.size(); ++i) {
    if (clouds[i] == nullptr) return InvalidArgumentError(CloudName(i, captions) + " is null");
    const PointBatch& cloud = *clouds[i];
    if (cloud.empty()) return InvalidArgumentError(CloudName(i, captions) + " has no points");
    const auto positions = cloud.positions();
    if (std::none_of(positions.begin(), positions.end(),
                     [](const Vec3f& p) { return p.allFinite(); })) {
      return InvalidArgumentError(CloudName(i, captions) + " has no point with finite coordinates");
    }
    if (options.color == ColorMode::kNormal && !cloud.has_normals()) {
      return InvalidArgumentError(
          CloudName(i, captions) +
          " has no normals to colour by (colour by feature or height instead)");
    }
  }
  return Status::Ok();
}

PanelLayout Layout(const RenderOptions& options, std::span<const std::string> captions) {
  PanelLayout layout;
  const bool any_caption = std::any_of(captions.begin(), captions.end(),
                                       [](const std::string& c) { return !c.empty(); });
  if (any_caption) {
    const int scale = std::clamp(std::min(options.width, options.height) / 200, 1, 4);
    const int strip = TextHeight(scale) + 2 * std::max(4, 3 * scale);
    if (2 * strip <= options.height) {  // else the panel is too small for a caption
      layout.caption_scale = scale;
      layout.caption_strip = strip;
    }
  }
  const int free_height = options.height - layout.caption_strip;
  const float margin = std::round(options.margin * float(std::min(options.width, free_height)));
  layout.viewport = {margin, float(layout.caption_strip) + margin,
                     std::max(float(options.width) - 2 * margin, 1.0f),
                     std::max(float(free_height) - 2 * margin, 1.0f)};
  return layout;
}

Scene MakeScene(std::span<const PointBatch* const> clouds, const RenderOptions& options,
                const PanelLayout& layout) {
  Scene scene;
  scene.camera = FitCamera(clouds, options.view, options.up, layout.viewport);
  scene.height_min = std::numeric_limits<float>::infinity();
  scene.height_max = -std::numeric_limits<float>::infinity();
  const int axis = options.up == UpAxis::kZ ? 2 : 1;
  for (const PointBatch* cloud : clouds) {
    for (const Vec3f& p : cloud->positions()) {
      if (!p.allFinite()) continue;
      scene.height_min = std::min(scene.height_min, p[axis]);
      scene.height_max = std::max(scene.height_max, p[axis]);
    }
  }
  return scene;
}

// The splats of one cloud.
class CloudSplats final : public SplatSource {
 public:
  CloudSplats(const PointBatch& cloud, const Scene& scene, const RenderOptions& options)
      : cloud_(cloud),
        scene_(scene),
        options_(options),
        spacing_(EstimateSpacing(cloud.positions())),
        to_pixels_(options.splat_scale * scene.camera.scale),
        lambert_(scene.camera),
        lift_features_(options.color == ColorMode::kFeature && cloud.has_features()) {}

  size_t size() const override { return cloud_.size(); }

  Splat Place(size_t i) const override {
    const Vec3f& p = cloud_.positions()[i];
    Splat splat;
    if (!p.allFinite()) {
      splat.x = std::numeric_limits<float>::quiet_NaN();
      return splat;
    }
    const ScreenPoint s = scene_.camera.Project(p);
    splat.x = s.x;
    splat.y = s.y;
    splat.depth = s.depth;
    if (lift_features_ && cloud_.features()[i] != Feature::kFlat) splat.depth += spacing_[i];
    splat.radius = std::clamp(spacing_[i] * to_pixels_, kMinSplatRadius, options_.max_splat_radius);
    return splat;
  }

  Rgb Color(size_t i, const Splat&) const override {
    if (options_.color == ColorMode::kNormal) return NormalColor(cloud_.normals()[i]);
    Rgb base;
    if (options_.color == ColorMode::kFeature) {
      base = cloud_.has_features() ? FeatureColor(cloud_.features()[i]) : kFlatColor;
    } else {
      const float range = scene_.height_max - scene_.height_min;
      const float h = cloud_.positions()[i][options_.up == UpAxis::kZ ? 2 : 1];
      base = HeightColor(range > 0 ? (h - scene_.height_min) / range : 0.5f);
    }
    if (!options_.shade) return base;
    if (cloud_.has_normals()) return Scaled(base, lambert_.Intensity(cloud_.normals()[i]));
    return Scaled(base,
                  DepthIntensity(scene_.camera.toward.dot(cloud_.positions()[i]), scene_.camera));
  }

 private:
  const PointBatch& cloud_;
  const Scene& scene_;
  const RenderOptions& options_;
  const std::vector<float> spacing_;
  const float to_pixels_;
  const Lambert lambert_;
  const bool lift_features_;
};

void DrawCaption(Image& image, int panel_left, const std::string& caption,
                 const PanelLayout& layout, const RenderOptions& options) {
  if (layout.caption_scale == 0 || caption.empty()) return;
  const int pad = std::max(4, 3 * layout.caption_scale);
  const int room = options.width - 2 * pad;
  int scale = layout.caption_scale;
  while (scale > 1 && TextWidth(caption, scale) > room) --scale;
  std::string text = caption;
  if (TextWidth(text, scale) > room) {
    const int fits = std::max((room / scale + 1) / kGlyphAdvance, 0);
    text = fits > 2 ? caption.substr(0, size_t(fits - 2)) + ".." : caption.substr(0, size_t(fits));
  }
  const int x = panel_left + (options.width - TextWidth(text, scale)) / 2;
  const int y = (layout.caption_strip - TextHeight(scale)) / 2;
  DrawText(image, x, y, text, scale, options.caption_color);
}

}  // namespace

const char* ColorModeName(ColorMode mode) {
  switch (mode) {
    case ColorMode::kFeature:
      return "feature";
    case ColorMode::kNormal:
      return "normal";
    case ColorMode::kHeight:
      return "height";
  }
  return "?";
}

Result<Image> RenderClouds(std::span<const PointBatch* const> clouds,
                           std::span<const std::string> captions, const RenderOptions& options) {
  PCM_RETURN_IF_ERROR(ValidateClouds(clouds, captions, options));
  PCM_RETURN_IF_ERROR(ValidateOptions(options, clouds.size()));
  const PanelLayout layout = Layout(options, captions);
  Image image(options.width * int(clouds.size()), options.height, options.background);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    const Scene scene = MakeScene(clouds, options, layout);
    SplatCanvas canvas(options.width, options.height);
    for (size_t i = 0; i < clouds.size(); ++i) {
      if (i > 0) canvas.Clear();
      canvas.DrawAll(CloudSplats(*clouds[i], scene, options));
      const int left = int(i) * options.width;
      canvas.CopyTo(image, left, 0);
      if (!captions.empty()) DrawCaption(image, left, captions[i], layout, options);
    }
  });
  return image;
}

Result<Image> RenderCloud(const PointBatch& cloud, const RenderOptions& options) {
  const PointBatch* clouds[] = {&cloud};
  return RenderClouds(clouds, {}, options);
}

}  // namespace pcm
