#include "tests/soak/server_monitor.h"

#include <cmath>

namespace pcm::soak {

ServerMonitor::ServerMonitor(const ServeChild& server, double sample_every,
                             std::function<void(double, const RssSample&)> report_minute)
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

void ServerMonitor::Run() {
  int minutes_reported = 0;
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
    {
      std::lock_guard lock(mu_);
      samples_.push_back(sample);
    }
    if (sample.seconds >= 60.0 * (minutes_reported + 1)) {
      minutes_reported = static_cast<int>(std::floor(sample.seconds / 60));
      report_minute_(sample.seconds, sample);
    }
  }
}

}  // namespace pcm::soak
