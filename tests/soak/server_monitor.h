// Watches the soak run's server while the clients run: its resident memory every few seconds,
// and a progress line every minute.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "tests/soak/serve_child.h"

namespace pcm::soak {

struct RssSample {
  double seconds = 0;  // since the monitor started
  uint64_t bytes = 0;  // VmRSS then
};

// The most the server held at any moment of one minute (VmHWM, reset at each minute's start): a
// peak that no sampling can miss.
struct MinutePeak {
  int minute = 0;  // 1 for the first minute of the run
  uint64_t bytes = 0;
};

class ServerMonitor {
 public:
  // Samples `server` (which must outlive this, and whose peak it resets) every `sample_every`
  // seconds on a thread of its own, and at the end of every minute takes its peak and calls
  // `report_minute(last sample, the minute's peak)` there.
  ServerMonitor(ServeChild& server, double sample_every,
                std::function<void(const RssSample&, const MinutePeak&)> report_minute);
  // Stops the thread and joins it.
  ~ServerMonitor();
  ServerMonitor(const ServerMonitor&) = delete;
  ServerMonitor& operator=(const ServerMonitor&) = delete;

  // The samples and the minutes' peaks so far (none is taken once the server's /proc entry is
  // gone).
  std::vector<RssSample> Samples() const;
  std::vector<MinutePeak> MinutePeaks() const;

 private:
  void Run();

  ServeChild& server_;
  const double sample_every_;
  const std::function<void(const RssSample&, const MinutePeak&)> report_minute_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mu_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::vector<RssSample> samples_;
  std::vector<MinutePeak> peaks_;
  std::thread thread_;  // last: started once the members above are
};

}  // namespace pcm::soak
