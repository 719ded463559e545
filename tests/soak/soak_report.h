// The soak run's report: a line a minute while it runs, and the figures and targets at the end.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "tests/soak/server_monitor.h"
#include "tests/soak/soak_tally.h"

namespace pcm::soak {

struct SoakReport {
  std::map<std::string, OutcomeCounts> by_kind;
  std::vector<std::string> unexpected;  // the first few, as Tally keeps them
  std::vector<RssSample> rss;
  std::vector<MinutePeak> peaks;
  double warm_up_seconds = 60;  // RSS must not climb by more than 10 % after this
  double wall_seconds = 0;      // the clients' run
  size_t fds_first = 0;         // the server's descriptors before the first call
  size_t fds_last = 0;          // and after the last, once settled
  size_t files_left = 0;        // entries left under the work dir
  uint64_t rss_idle = 0;        // VmRSS once the clients have stopped and the server settled
  Status server_exit_status;    // of the SIGTERM at the end
  int server_exit_code = -1;
};

// "[ 3:00] 1234 done, ... | rss 45.2 MiB, peak 60.1 MiB | fds 23".
void PrintMinute(const OutcomeCounts& total, const RssSample& sample, const MinutePeak& peak,
                 const Result<size_t>& fds);

// Prints the figures and each target (every good job exact, no unexpected outcome, neither the
// RSS samples nor the minutes' peaks climbing by more than 10 % after the warm-up, no descriptor or
// file left, the server's exit 0 at SIGTERM); true when all are met.
bool PrintReport(const SoakReport& report);

}  // namespace pcm::soak
