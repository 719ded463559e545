#include "client/stop_signals.h"

#include <pthread.h>

namespace pcm::client {

namespace {

constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

StopSignals::StopSignals() {
  sigemptyset(&signals_);
  for (const int signal : kStopSignals) {
    struct sigaction action {};
    if (sigaction(signal, nullptr, &action) == 0 && action.sa_handler == SIG_IGN) continue;
    sigaddset(&signals_, signal);
  }
  pthread_sigmask(SIG_BLOCK, &signals_, &previous_mask_);
  waiter_ = std::thread([this] { Wait(); });
}

StopSignals::~StopSignals() {
  stopping_.store(true);
  // Blocked in the waiter as everywhere: sigwait takes this one and sees stopping_. (Directed at
  // the waiter, so it wakes it even when the process inherited all three as ignored.)
  pthread_kill(waiter_.native_handle(), SIGTERM);
  waiter_.join();
  pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
}

void StopSignals::Wait() {
  sigset_t wake = signals_;
  sigaddset(&wake, SIGTERM);  // the destructor's wake-up, blocked since it is in signals_ or
  pthread_sigmask(SIG_BLOCK, &wake, nullptr);  // blocked here now
  for (;;) {
    int signal = 0;
    if (sigwait(&wake, &signal) != 0) continue;
    if (stopping_.load()) return;
    if (!sigismember(&signals_, signal)) continue;
    if (received_.load() == 0) {
      received_.store(signal);
      cancelled_.store(true);
      continue;
    }
    // A second signal: the user will not wait for the job to unwind.
    struct sigaction action {};
    action.sa_handler = SIG_DFL;
    sigaction(signal, &action, nullptr);
    sigset_t only;
    sigemptyset(&only);
    sigaddset(&only, signal);
    pthread_sigmask(SIG_UNBLOCK, &only, nullptr);
    pthread_kill(pthread_self(), signal);
  }
}

}  // namespace pcm::client
