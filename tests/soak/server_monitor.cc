#include "tests/soak/server_monitor.h"

#include <cmath>
#include <optional>

namespace pcm::soak {

ServerMonitor::ServerMonitor(ServeChild& server, double sample_every,
                             std::function<void(const RssSample&, const MinutePeak&)> report_minute)
    : server_(server),
      sample_every_(sample_every),
      report_minute_(std::move(report_minute)),
      thread_([this] { Run(); }) {}

ServerMonitor::~ServerMonitor() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::vector<RssSample> ServerMonitor::Samples() const {
  std::lock_guard lock(mu_);
  return samples_;
}

std::vector<MinutePeak> ServerMonitor::MinutePeaks() const {
  std::lock_guard lock(mu_);
  return peaks_;
}

void ServerMonitor::Run() {
  int minutes_done = 0;
  for (int tick = 0;; ++tick) {
    const auto next = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(sample_every_ * tick));
    {
      std::unique_lock lock(mu_);
      if (wake_.wait_until(lock, next, [&] { return stopping_; })) return;
    }
    const Result<uint64_t> rss = server_.ResidentBytes();
    if (!rss.ok()) continue;
    const RssSample sample{sample_every_ * tick, *rss};
    std::optional<MinutePeak> peak;
    if (tick == 0) {
      (void)server_.PeakResidentBytes();  // the server's start-up's peak, not the run's
    } else if (sample.seconds >= 60.0 * (minutes_done + 1)) {
      minutes_done = static_cast<int>(std::floor(sample.seconds / 60));
      const Result<uint64_t> bytes = server_.PeakResidentBytes();
      if (bytes.ok()) peak = MinutePeak{minutes_done, *bytes};
    }
    {
      std::lock_guard lock(mu_);
      samples_.push_back(sample);
      if (peak) peaks_.push_back(*peak);
    }
    if (peak) report_minute_(sample, *peak);
  }
}

}  // namespace pcm::soak
