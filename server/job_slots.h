// Admission and threads of running jobs: --max-jobs, draining at shutdown, and the threads jobs
// run on (joined, never detached).
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <list>
#include <mutex>
#include <thread>
#include <vector>

#include "core/base/status.h"

namespace pcm::server {

// Counts running jobs against a limit. Thread-safe.
class JobSlots {
 public:
  explicit JobSlots(int max_jobs) : max_jobs_(max_jobs) {}

  // OK and one slot taken; RESOURCE_EXHAUSTED when max_jobs run already (no queue);
  // UNAVAILABLE once draining.
  Status Acquire();
  void Release();
  // From now on Acquire() answers UNAVAILABLE.
  void StartDraining();
  int running() const;
  bool draining() const;
  // Blocks until no job runs or `deadline` passes; true when none runs.
  bool WaitIdle(std::chrono::steady_clock::time_point deadline);

 private:
  const int max_jobs_;
  mutable std::mutex mu_;
  std::condition_variable idle_;
  int running_ = 0;
  bool draining_ = false;
};

// Runs each job on a thread of its own. A finished thread is joined by the next Start() or by
// JoinAll(); the destructor joins everything. Thread-safe.
class WorkerThreads {
 public:
  WorkerThreads() = default;
  ~WorkerThreads() { JoinAll(); }
  WorkerThreads(const WorkerThreads&) = delete;
  WorkerThreads& operator=(const WorkerThreads&) = delete;

  void Start(std::function<void()> work);
  // Blocks until every started thread has finished, and joins them.
  void JoinAll();

 private:
  void JoinFinished();

  std::mutex mu_;
  std::condition_variable changed_;
  std::list<std::thread> running_;
  std::vector<std::list<std::thread>::iterator> finished_;
};

}  // namespace pcm::server
