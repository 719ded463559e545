#include "tests/soak/soak_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <fmt/format.h>

namespace pcm::soak {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;
constexpr double kRssDriftTarget = 0.10;

std::string MinutesSeconds(double seconds) {
  const int whole = static_cast<int>(seconds);
  return fmt::format("{:2}:{:02}", whole / 60, whole % 60);
}

const char* Verdict(bool met) { return met ? "met" : "MISSED"; }

void PrintCounts(const std::string& kind, const OutcomeCounts& c) {
  std::printf("  %-20s %8llu %8llu %12llu %11llu\n", kind.c_str(),
              static_cast<unsigned long long>(c.done), static_cast<unsigned long long>(c.refused),
              static_cast<unsigned long long>(c.failed_as_expected),
              static_cast<unsigned long long>(c.unexpected));
}

// Each minute's smallest and largest VmRSS sample, and its peak.
void PrintRssByMinute(const SoakReport& report) {
  struct Minute {
    uint64_t low = UINT64_MAX, high = 0, peak = 0;
  };
  std::map<int, Minute> by_minute;
  for (const RssSample& s : report.rss) {
    // A sample at 60 s ends minute 1, as the minute's peak does.
    Minute& minute = by_minute[std::max(1, static_cast<int>(std::ceil(s.seconds / 60)))];
    minute.low = std::min(minute.low, s.bytes);
    minute.high = std::max(minute.high, s.bytes);
  }
  for (const MinutePeak& peak : report.peaks) by_minute[peak.minute].peak = peak.bytes;
  std::printf(
      "server RSS, MiB, a minute at a time (samples taken: %zu): smallest and largest sample, "
      "peak (VmHWM)\n",
      report.rss.size());
  for (const auto& [minute, m] : by_minute) {
    const std::string peak = m.peak > 0 ? fmt::format("{:7.1f}", m.peak / kMiB) : "      -";
    std::printf("  minute %3d: %7.1f %7.1f %s\n", minute, m.low / kMiB, m.high / kMiB,
                peak.c_str());
  }
}

// Points (seconds, bytes): their smallest and largest value, and the rise of their least-squares
// line from the first point's time to the last's, as a share of their mean. REQUIRES: two points
// at different times.
struct Trend {
  double low = 0, high = 0, mean = 0;
  double rise_share = 0;
};
Trend TrendOf(const std::vector<std::pair<double, double>>& points) {
  double t_mean = 0, y_mean = 0;
  Trend trend{points[0].second, points[0].second};
  for (const auto& [t, y] : points) {
    t_mean += t / static_cast<double>(points.size());
    y_mean += y / static_cast<double>(points.size());
    trend.low = std::min(trend.low, y);
    trend.high = std::max(trend.high, y);
  }
  double covariance = 0, variance = 0;
  for (const auto& [t, y] : points) {
    covariance += (t - t_mean) * (y - y_mean);
    variance += (t - t_mean) * (t - t_mean);
  }
  trend.mean = y_mean;
  trend.rise_share = covariance / variance * (points.back().first - points.front().first) / y_mean;
  return trend;
}

// Prints `what`'s trend; true when its line rises (or falls) by at most the target.
bool PrintTrend(const char* what, const std::vector<std::pair<double, double>>& points) {
  if (points.size() < 2) {
    std::printf("%s: %zu, too few to judge: %s\n", what, points.size(), Verdict(false));
    return false;
  }
  const Trend trend = TrendOf(points);
  const bool met = std::abs(trend.rise_share) <= kRssDriftTarget;
  std::printf(
      "%s (%zu): min %.1f MiB, max %.1f MiB, mean %.1f MiB; their line moves %+.1f %% of "
      "the mean over the run (target: within %.0f %%): %s\n",
      what, points.size(), trend.low / kMiB, trend.high / kMiB, trend.mean / kMiB,
      100 * trend.rise_share, 100 * kRssDriftTarget, Verdict(met));
  return met;
}

// The RSS target, after the warm-up: neither the 10 s samples nor the minutes' peaks (VmHWM,
// which no sampling can miss) climb by more than 10 % over the run, by their least-squares lines.
// Their spread is printed, not judged: a sample, and a minute's peak, swing by more than that with
// which jobs happen to run together (four Compares with a mesh, or four malformed streams).
bool RssFlat(const SoakReport& report) {
  std::vector<std::pair<double, double>> samples, peaks;
  for (const RssSample& s : report.rss) {
    if (s.seconds >= report.warm_up_seconds) samples.emplace_back(s.seconds, s.bytes);
  }
  for (const MinutePeak& peak : report.peaks) {
    if (60.0 * (peak.minute - 1) >= report.warm_up_seconds) {
      peaks.emplace_back(60.0 * peak.minute, peak.bytes);
    }
  }
  std::printf("RSS once the clients had stopped: %.1f MiB\n", report.rss_idle / kMiB);
  const bool samples_flat = PrintTrend("RSS samples after the warm-up", samples);
  const bool peaks_flat = PrintTrend("peak RSS of the minutes after the warm-up", peaks);
  return samples_flat && peaks_flat;
}

}  // namespace

void PrintMinute(const OutcomeCounts& total, const RssSample& sample, const MinutePeak& peak,
                 const Result<size_t>& fds) {
  std::printf("[%s] %s | rss %.1f MiB, peak %.1f MiB | fds %s\n",
              MinutesSeconds(sample.seconds).c_str(), Describe(total).c_str(), sample.bytes / kMiB,
              peak.bytes / kMiB, fds.ok() ? std::to_string(*fds).c_str() : "?");
  std::fflush(stdout);
}

bool PrintReport(const SoakReport& report) {
  std::printf("\npcm soak: the clients ran %.1f s\n", report.wall_seconds);
  std::printf("  %-20s %8s %8s %12s %11s\n", "calls", "done", "refused", "as expected",
              "unexpected");
  OutcomeCounts total;
  uint64_t good_done = 0;
  for (const auto& [kind, counts] : report.by_kind) {
    PrintCounts(kind, counts);
    total.Add(counts);
    if (kind.rfind("good ", 0) == 0) good_done += counts.done;
  }
  PrintCounts("total", total);
  PrintRssByMinute(report);

  bool met = true;
  const bool exact = total.unexpected == 0 && good_done > 0;
  std::printf(
      "good jobs exact: %llu, unexpected outcomes: %llu (target: none, and some good "
      "jobs): %s\n",
      static_cast<unsigned long long>(good_done), static_cast<unsigned long long>(total.unexpected),
      Verdict(exact));
  for (const std::string& detail : report.unexpected) std::printf("  %s\n", detail.c_str());
  met &= exact;
  met &= RssFlat(report);
  const bool fds_met = report.fds_last <= report.fds_first;
  std::printf("descriptors: %zu before the first call, %zu after the last (target: no more): %s\n",
              report.fds_first, report.fds_last, Verdict(fds_met));
  met &= fds_met;
  std::printf("files left in the work dir: %zu (target 0): %s\n", report.files_left,
              Verdict(report.files_left == 0));
  met &= report.files_left == 0;
  const bool exit_met = report.server_exit_status.ok() && report.server_exit_code == 0;
  std::printf("pcm serve at SIGTERM: %s (target: exit 0): %s\n",
              report.server_exit_status.ok()
                  ? fmt::format("exit {}", report.server_exit_code).c_str()
                  : report.server_exit_status.ToString().c_str(),
              Verdict(exit_met));
  met &= exit_met;
  std::printf("%s\n", met ? "all targets met" : "targets missed");
  return met;
}

}  // namespace pcm::soak
