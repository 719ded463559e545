// A one-line progress bar on a terminal's stderr; silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <string>

#include "core/base/job_context.h"

namespace pcm::client {

class ProgressBar {
 public:
  // Shows nothing unless `enabled` and stderr is a terminal.
  explicit ProgressBar(bool enabled);
  ~ProgressBar();  // clears the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(const Progress& progress);

 private:
  bool active_;
  std::chrono::steady_clock::time_point last_draw_;
  bool drawn_ = false;
};

}  // namespace pcm::client
