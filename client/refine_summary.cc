#include "client/refine_summary.h"

#include <fmt/format.h>

#include "client/summary.h"
#include "core/base/byte_size.h"

namespace pcm::client {

nlohmann::json RefineJson(const RefineJobSummary& summary) {
  const RefineStats& s = summary.stats;
  nlohmann::json rounds = nlohmann::json::array();
  for (const RefineRound& r : s.rounds) {
    rounds.push_back(
        {{"points_before", r.points_before}, {"spokes", r.candidates}, {"added", r.added}});
  }
  return {
      {"input_format", summary.input_format},
      {"input_points", s.input_points},
      {"target_points", s.target_points},
      {"output_points", s.output_points},
      {"target_reached", s.target_reached},
      {"shortfall", s.shortfall},
      {"rounds", rounds},
      {"added_by_feature",
       {{"flat", s.added_by_feature[0]},
        {"crease", s.added_by_feature[1]},
        {"corner", s.added_by_feature[2]}}},
      {"input_extent", {s.input_extent.x(), s.input_extent.y(), s.input_extent.z()}},
      {"output_extent", {s.output_extent.x(), s.output_extent.y(), s.output_extent.z()}},
      {"extent_change", s.extent_change},
      {"mean_projection", s.mean_projection},
      {"seconds",
       {{"read", summary.seconds_read},
        {"refine", s.seconds},
        {"write", summary.seconds_write},
        {"total", summary.seconds_total}}},
      {"outliers", summary.outliers},
      {"tiles", summary.tiles},
      {"peak_disk_bytes", summary.peak_disk_bytes},
      {"output_points_per_second",
       summary.seconds_total > 0 ? s.output_points / summary.seconds_total : 0.0},
  };
}

std::string RefineText(const RefineJobSummary& summary) {
  const RefineStats& s = summary.stats;
  std::string text =
      fmt::format("  points         {} in, {} out (target {})\n", Grouped(s.input_points),
                  Grouped(s.output_points), Grouped(s.target_points));
  text += OutlierLine(summary.outliers);
  for (size_t r = 0; r < s.rounds.size(); ++r) {
    text += fmt::format("  round {}        {} points, {} spokes, {} added\n", r + 1,
                        Grouped(s.rounds[r].points_before), Grouped(s.rounds[r].candidates),
                        Grouped(s.rounds[r].added));
  }
  text += fmt::format("  added          flat {}, crease {}, corner {}\n",
                      Grouped(s.added_by_feature[0]), Grouped(s.added_by_feature[1]),
                      Grouped(s.added_by_feature[2]));
  text += fmt::format(
      "  shape          box extent change {:+.3f} % (largest axis); new points moved {:.2e} of "
      "the diagonal onto the surface\n",
      100 * s.extent_change, s.mean_projection);
  if (summary.tiles > 1) {
    text += fmt::format("  tiles          up to {} a round, peak disk {}\n", Grouped(summary.tiles),
                        FormatByteSize(summary.peak_disk_bytes));
  }
  const double rate = summary.seconds_total > 0 ? s.output_points / summary.seconds_total : 0;
  text += fmt::format(
      "  time           {:.2f} s (read {:.2f}, refine {:.2f}, write {:.2f}): {} output "
      "points/s\n",
      summary.seconds_total, summary.seconds_read, s.seconds, summary.seconds_write,
      Grouped(static_cast<uint64_t>(rate)));
  return text;
}

}  // namespace pcm::client
