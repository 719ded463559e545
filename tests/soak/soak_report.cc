#include "tests/soak/soak_report.h"

#include <algorithm>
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

// Each minute's smallest and largest sample.
void PrintRssByMinute(const std::vector<RssSample>& samples) {
  std::map<int, std::pair<uint64_t, uint64_t>> by_minute;
  for (const RssSample& s : samples) {
    const int minute = static_cast<int>(s.seconds / 60);
    auto [it, fresh] = by_minute.try_emplace(minute, s.bytes, s.bytes);
    it->second.first = std::min(it->second.first, s.bytes);
    it->second.second = std::max(it->second.second, s.bytes);
  }
  std::printf("server RSS, MiB, each minute's smallest and largest of %zu samples:\n",
              samples.size());
  for (const auto& [minute, range] : by_minute) {
    std::printf("  minute %3d: %7.1f %7.1f\n", minute + 1, range.first / kMiB, range.second / kMiB);
  }
}

// The RSS target: after the warm-up, the largest sample within 10 % of the smallest.
bool RssFlat(const SoakReport& report) {
  std::vector<uint64_t> after;
  for (const RssSample& s : report.rss) {
    if (s.seconds >= report.warm_up_seconds) after.push_back(s.bytes);
  }
  if (after.size() < 2) {
    std::printf("RSS after the %.0f s warm-up: %zu samples, too few to judge: MISSED\n",
                report.warm_up_seconds, after.size());
    return false;
  }
  const auto [low, high] = std::minmax_element(after.begin(), after.end());
  const double spread = static_cast<double>(*high - *low) / static_cast<double>(*low);
  const bool met = spread <= kRssSpreadTarget;
  std::printf(
      "RSS after the %.0f s warm-up (%zu samples): min %.1f MiB, max %.1f MiB, "
      "spread %.1f %% (target %.0f %%): %s\n",
      report.warm_up_seconds, after.size(), *low / kMiB, *high / kMiB, 100 * spread,
      100 * kRssSpreadTarget, Verdict(met));
  return met;
}

}  // namespace

void PrintMinute(double seconds, const OutcomeCounts& total, const RssSample& sample,
                 const Result<size_t>& fds) {
  std::printf("[%s] %s | rss %.1f MiB | fds %s\n", MinutesSeconds(seconds).c_str(),
              Describe(total).c_str(), sample.bytes / kMiB,
              fds.ok() ? std::to_string(*fds).c_str() : "?");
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
  PrintRssByMinute(report.rss);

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
