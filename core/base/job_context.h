// What a caller hands a long-running core function besides its inputs: a way to stop it and a way
// to hear how far it got. Core never prints; it reports through these.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string_view>

namespace pcm {

// A phase of a job, for progress reports.
enum class Phase : int {
  kRead = 0,
  kBuild = 1,
  kAnalyze = 2,
  kSelect = 3,
  kWrite = 4,
  kRefine = 5,
  kSpill = 6,       // tiled engine pass 1: the input to disk, with its box and count
  kPartition = 7,   // pass 2: points per coarse cell, cells merged into tiles
  kDistribute = 8,  // pass 3: each point to its tile's file
};

const char* PhaseName(Phase phase);

struct Progress {
  Phase phase = Phase::kRead;
  uint64_t done = 0;
  uint64_t total = 0;  // 0 when unknown
};

struct JobContext {
  // Set by another thread to ask the job to stop; the job then returns CANCELLED. May be null.
  const std::atomic<bool>* cancelled = nullptr;
  // Called at most a few hundred times a job, from one thread at a time (not always the
  // caller's: the tiled engine reports its output from the thread writing it). May be empty.
  std::function<void(const Progress&)> on_progress{};
  // Worker threads for parallel steps; 0 = all cores. Results do not depend on it.
  int threads = 0;

  bool IsCancelled() const {
    return cancelled != nullptr && cancelled->load(std::memory_order_relaxed);
  }
  void Report(Phase phase, uint64_t done, uint64_t total) const {
    if (on_progress) on_progress(Progress{phase, done, total});
  }
};

}  // namespace pcm
