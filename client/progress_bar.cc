#include "client/progress_bar.h"

#include <cstdio>

#include <unistd.h>

namespace pcm::client {

ProgressBar::ProgressBar(bool enabled) : active_(enabled && isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
  if (active_ && drawn_) std::fprintf(stderr, "\r\033[K");
}

void ProgressBar::Update(const Progress& progress) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  constexpr int kWidth = 30;
  const double share =
      progress.total > 0 ? static_cast<double>(progress.done) / progress.total : 0.0;
  const int filled = progress.total > 0 ? static_cast<int>(share * kWidth + 0.5) : 0;
  std::string bar(filled, '#');
  bar.resize(kWidth, progress.total > 0 ? '.' : ' ');
  if (progress.total > 0) {
    std::fprintf(stderr, "\r\033[K%-8s [%s] %5.1f %%", PhaseName(progress.phase), bar.c_str(),
                 100 * share);
  } else {
    std::fprintf(stderr, "\r\033[K%-8s %llu points", PhaseName(progress.phase),
                 static_cast<unsigned long long>(progress.done));
  }
  std::fflush(stderr);
}

}  // namespace pcm::client
