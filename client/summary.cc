#include "client/summary.h"

#include <cstdio>

#include <fmt/format.h>

#include "core/base/byte_size.h"
#include "core/tiles/outlier_fence.h"

namespace pcm::client {

namespace {

double PointsPerSecond(const SimplifyJobSummary& s) {
  return s.seconds_total > 0 ? s.stats.input_points / s.seconds_total : 0;
}

}  // namespace

nlohmann::json SummaryJson(const SimplifyJobSummary& summary) {
  const SimplifyStats& s = summary.stats;
  nlohmann::json leaves_by_class, leaves_by_rule, points_by_feature;
  for (int c = 0; c < kLeafClassCount; ++c) {
    leaves_by_class[LeafClassName(static_cast<LeafClass>(c))] = s.leaves_by_class[c];
  }
  for (int r = 0; r < kClassRuleCount; ++r) {
    leaves_by_rule[ClassRuleName(static_cast<ClassRule>(r))] = s.leaves_by_rule[r];
  }
  for (int f = 0; f < kFeatureCount; ++f) {
    points_by_feature[FeatureName(static_cast<Feature>(f))] = s.points_by_feature[f];
  }
  return {
      {"input_format", summary.input_format},
      {"input_points", s.input_points},
      {"requested_points", s.requested_points},
      {"output_points", s.output_points},
      {"requested_rate", s.requested_rate},
      {"achieved_rate", s.achieved_rate},
      {"target_reached", s.target_reached},
      {"shortfall", s.shortfall},
      {"leaves", s.leaves},
      {"leaves_by_class", leaves_by_class},
      {"leaves_by_rule", leaves_by_rule},
      {"fell_through_thresholds", s.leaves_by_rule[static_cast<int>(ClassRule::kNearest)]},
      {"special_merged", s.special_merged},
      {"points_by_feature", points_by_feature},
      {"outliers", summary.outliers},
      {"tiles", summary.tiles},
      {"peak_disk_bytes", summary.peak_disk_bytes},
      {"seconds",
       {{"read", summary.seconds_read},
        {"first_output", summary.seconds_first_output},
        {"octree", s.seconds_build},
        {"analyze", s.seconds_analyze},
        {"select", s.seconds_select},
        {"write", summary.seconds_write},
        {"total", summary.seconds_total}}},
      {"input_points_per_second", PointsPerSecond(summary)},
  };
}

std::string OutlierLine(uint64_t outliers) {
  if (outliers == 0) return "";
  return fmt::format(
      "  outliers       {} set aside, more than {:g} times the bulk's size from it (not in the "
      "input points)\n",
      Grouped(outliers), kFenceReach);
}

std::string SummaryText(const SimplifyJobSummary& summary) {
  const SimplifyStats& s = summary.stats;
  auto leaves = [&](LeafClass c) { return Grouped(s.leaves_by_class[static_cast<int>(c)]); };
  auto rule = [&](ClassRule r) { return Grouped(s.leaves_by_rule[static_cast<int>(r)]); };
  auto tagged = [&](Feature f) { return Grouped(s.points_by_feature[static_cast<int>(f)]); };
  std::string text;
  text += fmt::format("  input points   {} ({})\n", Grouped(s.input_points), summary.input_format);
  text += OutlierLine(summary.outliers);
  text += fmt::format("  output points  {}\n", Grouped(s.output_points));
  text += fmt::format("  rate           requested {:.2f} %, achieved {:.2f} %\n",
                      100 * s.requested_rate, 100 * s.achieved_rate);
  if (!s.target_reached) text += fmt::format("  NOT REACHED    {}\n", s.shortfall);
  text += fmt::format(
      "  leaves         {}: flat {}, crease {}, corner {}, special {} ({} merged into features)\n",
      Grouped(s.leaves), leaves(LeafClass::kFlat), leaves(LeafClass::kCrease),
      leaves(LeafClass::kCorner), leaves(LeafClass::kSpecial), Grouped(s.special_merged));
  text += fmt::format(
      "  decided by     thresholds {}/{}/{} (corner/crease/flat), fell through {}, "
      "plane fit {}\n",
      rule(ClassRule::kCornerThreshold), rule(ClassRule::kCreaseThreshold),
      rule(ClassRule::kFlatThreshold), rule(ClassRule::kNearest), rule(ClassRule::kPlaneFit));
  text += fmt::format("  points tagged  flat {}, crease {}, corner {}\n", tagged(Feature::kFlat),
                      tagged(Feature::kCrease), tagged(Feature::kCorner));
  if (summary.tiles > 1) {
    text += fmt::format("  tiles          {}, peak disk {}\n", Grouped(summary.tiles),
                        FormatByteSize(summary.peak_disk_bytes));
  }
  text += fmt::format(
      "  time           {:.2f} s (read {:.2f}, octree {:.2f}, analyze {:.2f}, select {:.2f}, "
      "write {:.2f}): {} input points/s\n",
      summary.seconds_total, summary.seconds_read, s.seconds_build, s.seconds_analyze,
      s.seconds_select, summary.seconds_write,
      Grouped(static_cast<uint64_t>(PointsPerSecond(summary))));
  return text;
}

}  // namespace pcm::client
