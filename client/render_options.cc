#include "client/render_options.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <limits>
#include <utility>

#include "core/text/grouped.h"

namespace pcm::client {

namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}

// A decimal integer, the whole of `text` (no sign); values beyond int become INT_MAX.
bool ParseSide(std::string_view text, int& value) {
  if (text.empty() || !std::all_of(text.begin(), text.end(),
                                   [](unsigned char c) { return std::isdigit(c) != 0; })) {
    return false;
  }
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) value = std::numeric_limits<int>::max();
  return end == text.data() + text.size();
}

template <typename T, size_t N>
Result<T> ParseName(std::string_view flag, std::string_view text,
                    const std::pair<const char*, T> (&names)[N]) {
  const std::string lower = Lower(text);
  std::string allowed;
  for (const auto& [name, value] : names) {
    if (lower == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  return InvalidArgumentError(std::string(flag) + " '" + std::string(text) + "': expected one of " +
                              allowed);
}

}  // namespace

Result<PanelSize> ParseSize(std::string_view text) {
  const auto bad = [&](const std::string& why) {
    return InvalidArgumentError("--size '" + std::string(text) + "': " + why);
  };
  size_t split = text.find_first_of("xX"), separator = 1;
  if (split == std::string_view::npos && (split = text.find("\u00d7")) != std::string_view::npos) {
    separator = std::string_view("\u00d7").size();
  }
  if (split == std::string_view::npos) return bad("expected WIDTHxHEIGHT in pixels, e.g. 800x600");
  PanelSize size;
  if (!ParseSide(text.substr(0, split), size.width) ||
      !ParseSide(text.substr(split + separator), size.height)) {
    return bad("width and height must be whole numbers of pixels, e.g. 800x600");
  }
  if (size.width < 1 || size.height < 1) return bad("width and height must be at least 1 pixel");
  if (size.width > kMaxImageSide || size.height > kMaxImageSide) {
    return bad("width and height may be at most " + std::to_string(kMaxImageSide) + " pixels");
  }
  return size;
}

Result<View> ParseView(std::string_view text) {
  static constexpr std::pair<const char*, View> kNames[] = {
      {"front", View::kFront}, {"side", View::kSide}, {"top", View::kTop}, {"iso", View::kIso}};
  return ParseName("--view", text, kNames);
}

Result<ColorMode> ParseColorMode(std::string_view text) {
  static constexpr std::pair<const char*, ColorMode> kNames[] = {{"feature", ColorMode::kFeature},
                                                                 {"normal", ColorMode::kNormal},
                                                                 {"height", ColorMode::kHeight}};
  return ParseName("--color", text, kNames);
}

Result<UpAxis> ParseUpAxis(std::string_view text) {
  static constexpr std::pair<const char*, UpAxis> kNames[] = {{"z", UpAxis::kZ}, {"y", UpAxis::kY}};
  return ParseName("--up", text, kNames);
}

Result<RenderOptions> MakeRenderOptions(const RenderFlags& flags) {
  RenderOptions options;
  PCM_ASSIGN_OR_RETURN(options.color, ParseColorMode(flags.color));
  PCM_ASSIGN_OR_RETURN(const PanelSize size, ParseSize(flags.size));
  options.width = size.width;
  options.height = size.height;
  PCM_ASSIGN_OR_RETURN(options.view, ParseView(flags.view));
  PCM_ASSIGN_OR_RETURN(options.up, ParseUpAxis(flags.up));
  if (flags.threads < 0) {
    return InvalidArgumentError("--threads " + std::to_string(flags.threads) +
                                ": must be 0 (all cores) or positive");
  }
  options.threads = flags.threads;
  return options;
}

std::string CaptionFor(const std::string& path, uint64_t points) {
  std::string name = std::filesystem::path(path).filename().string();
  if (name.empty()) name = path;
  return name + " (" + Grouped(points) + (points == 1 ? " point)" : " points)");
}

}  // namespace pcm::client
