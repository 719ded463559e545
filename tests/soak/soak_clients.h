// The soak run's clients: each on a thread of its own draws a seeded mix of good jobs and hostile
// calls until the run ends, and tallies what the server answered.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/soak/good_jobs.h"
#include "tests/soak/soak_tally.h"

namespace pcm::soak {

struct ClientPlan {
  std::string address;                        // the server, host:port
  int clients = 8;                            // threads, each with its own channel and output files
  uint64_t seed = 1;                          // client i draws from Rng(seed, i)
  std::chrono::steady_clock::time_point end;  // no call starts after it
  double idle_timeout_seconds = 5;            // the server's --idle-timeout
  std::filesystem::path output_dir;           // the clients' output files, one each
  const std::atomic<bool>* stop = nullptr;    // set: stop early (a signal); may be null
};

// Runs the plan's clients over `jobs` (PrepareGoodJobs) and returns when all have ended.
void RunClients(const ClientPlan& plan, const std::vector<GoodJob>& jobs, Tally& tally);

}  // namespace pcm::soak
