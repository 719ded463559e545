#include "tests/soak/soak_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <fmt/format.h>

namespace pcm::soak {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;
constexpr double kRssSpreadTarget = 0.10;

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
      "server RSS, MiB, a minute at a time (%zu samples): smallest and largest sample, "
      "peak (VmHWM)\n",
      report.rss.size());
  for (const auto& [minute, m] : by_minute) {
    std::printf("  minute %3d: %7.1f %7.1f %7.1f\n", minute, m.low / kMiB, m.high / kMiB,
                m.peak / kMiB);
  }
}

// The smallest and largest of `values`, and how far apart, as a share of the smallest.
// REQUIRES: `values` is not empty.
struct Spread {
  uint64_t low = 0, high = 0;
  double share = 0;
};
Spread SpreadOf(const std::vector<uint64_t>& values) {
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  return {*low, *high, static_cast<double>(*high - *low) / static_cast<double>(*low)};
}

// The RSS target: after the warm-up, each minute's peak (VmHWM, which no sampling can miss)
// within 10 % of the smallest. The samples themselves vary more than that with how many jobs,
// and which, run at the instant: they are printed, not judged.
bool RssFlat(const SoakReport& report) {
  std::vector<uint64_t> samples, peaks;
  for (const RssSample& s : report.rss) {
    if (s.seconds >= report.warm_up_seconds) samples.push_back(s.bytes);
  }
  for (const MinutePeak& peak : report.peaks) {
    if (60.0 * (peak.minute - 1) >= report.warm_up_seconds) peaks.push_back(peak.bytes);
  }
  if (!samples.empty()) {
    const Spread rss = SpreadOf(samples);
    std::printf(
        "RSS samples after the %.0f s warm-up (%zu): min %.1f MiB, max %.1f MiB, %.1f %% "
        "apart\n",
        report.warm_up_seconds, samples.size(), rss.low / kMiB, rss.high / kMiB, 100 * rss.share);
  }
  std::printf("RSS once the clients had stopped: %.1f MiB\n", report.rss_idle / kMiB);
  if (peaks.size() < 2) {
    std::printf("peak RSS of the minutes after the warm-up: %zu minutes, too few to judge: %s\n",
                peaks.size(), Verdict(false));
    return false;
  }
  const Spread peak = SpreadOf(peaks);
  const bool met = peak.share <= kRssSpreadTarget;
  std::printf(
      "peak RSS of the %zu minutes after the warm-up: min %.1f MiB, max %.1f MiB, %.1f %% "
      "apart (target %.0f %%): %s\n",
      peaks.size(), peak.low / kMiB, peak.high / kMiB, 100 * peak.share, 100 * kRssSpreadTarget,
      Verdict(met));
  return met;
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
