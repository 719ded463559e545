// SIGINT, SIGTERM and SIGHUP as a request to stop the job a command runs in process, so that it
// unwinds and removes its temporary output and work directory instead of dying with them left.
#pragma once

#include <signal.h>

#include <atomic>
#include <thread>

namespace pcm::client {

// While one lives, SIGINT, SIGTERM and SIGHUP are blocked in the thread that made it and in every
// thread started after it, and a thread of its own takes them with sigwait. The first sets
// cancelled(), which the job sees through JobContext::cancelled and answers with CANCELLED; a
// second ends the process at once, by the signal's default action. A signal the process inherited
// as ignored (nohup's SIGHUP) stays ignored. Make it in main, before any other thread starts, and
// only for a command that watches cancelled(). Not copyable or movable.
class StopSignals {
 public:
  StopSignals();
  // Stops the waiting thread and restores the signal mask.
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // Set by the first signal; for JobContext::cancelled.
  const std::atomic<bool>* cancelled() const { return &cancelled_; }
  // The signal that asked to stop, or 0.
  int received() const { return received_.load(); }
  // The exit code of a command stopped by received(): 128 + the signal (130 for SIGINT, 143 for
  // SIGTERM, 129 for SIGHUP), as a shell reports a process the signal killed.
  int ExitCode() const { return 128 + received(); }

 private:
  void Wait();

  sigset_t signals_;
  sigset_t previous_mask_;
  std::atomic<bool> cancelled_{false};
  std::atomic<int> received_{0};
  std::atomic<bool> stopping_{false};
  std::thread waiter_;  // last: started once the rest is set
};

}  // namespace pcm::client
