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
  uint64_t bytes = 0;
};

class ServerMonitor {
 public:
  // Samples `server` (which must outlive this) every `sample_every` seconds on a thread of its
  // own, and every 60 s calls `report_minute(seconds, last sample)` there.
  ServerMonitor(const ServeChild& server, double sample_every,
                std::function<void(double, const RssSample&)> report_minute);
  // Stops the thread and joins it.
  ~ServerMonitor();
  ServerMonitor(const ServerMonitor&) = delete;
  ServerMonitor& operator=(const ServerMonitor&) = delete;

  // The samples so far (none is taken once the server's /proc entry is gone).
  std::vector<RssSample> Samples() const;

 private:
  void Run();

  const ServeChild& server_;
  const double sample_every_;
  const std::function<void(double, const RssSample&)> report_minute_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mu_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::vector<RssSample> samples_;
  std::thread thread_;  // last: started once the members above are
};

}  // namespace pcm::soak
