// How the codec benchmark counts what went wrong: jobs that could not run (exit 1) and targets
// missed (exit 2), as pcm_bench does.
#pragma once

#include <cstdio>

#include "core/base/status.h"

namespace pcm::bench {

struct Tally {
  int failed_jobs = 0;
  int missed_targets = 0;

  // Counts a target: "met", or "MISSED".
  const char* Target(bool met) {
    if (!met) ++missed_targets;
    return met ? "met" : "MISSED";
  }
  // A target that could not be measured (a job failed or a curve does not reach): a miss.
  const char* Unmeasured() {
    ++missed_targets;
    return "MISSED (not measured)";
  }
  // Prints the error to stderr and counts the job as failed.
  void Failed(const Status& status) {
    std::fprintf(stderr, "pcm_codec_bench: %s\n", status.ToString().c_str());
    ++failed_jobs;
  }
  int ExitCode() const { return failed_jobs > 0 ? 1 : missed_targets > 0 ? 2 : 0; }
};

}  // namespace pcm::bench
