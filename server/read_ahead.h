// The upload half of a call, as a job on a worker thread reads it: the reactor's gRPC callbacks
// only record what arrived and wake the job, never block; the job's Read() blocks. At most
// kReadAhead messages are read ahead of the job, so a slow job stops reading and HTTP/2 flow
// control stops the client: the server buffers a few chunks, never the cloud.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <utility>

namespace pcm::server {

// Messages read ahead of the job: a few chunks (65,536 points: 0.75 MiB each) hide the latency
// of one message at a time.
inline constexpr size_t kReadAhead = 4;

// Thread-safe. Reads start only once the job asked for its first message.
template <typename Request>
class ReadAhead {
 public:
  enum class Outcome {
    kMessage,    // `request` holds the next message
    kClosed,     // the client half-closed, or a read failed (the call may have ended)
    kCancelled,  // Cancel() was called
    kIdle,       // nothing arrived within the timeout
  };

  // `start_read` starts one gRPC read into the buffer it is given (the reactor's StartRead). It
  // is called without the lock held, on the job's thread or in OnReadDone.
  explicit ReadAhead(std::function<void(Request*)> start_read)
      : start_read_(std::move(start_read)) {}

  // The job's side: blocks until the next message, the end of the input, Cancel(), or `idle`
  // without any of them (zero: no limit).
  Outcome Read(Request* request, std::chrono::milliseconds idle = std::chrono::milliseconds(0)) {
    std::unique_lock lock(mu_);
    reading_ = true;
    MaybeStartRead(lock);
    lock.lock();
    const auto ready = [&] { return !inbox_.empty() || closed_ || cancelled_.load(); };
    if (idle.count() == 0) {
      changed_.wait(lock, ready);
    } else if (!changed_.wait_for(lock, idle, ready)) {
      return Outcome::kIdle;
    }
    if (cancelled_.load()) return Outcome::kCancelled;
    if (inbox_.empty()) return Outcome::kClosed;
    request->Swap(&inbox_.front());
    inbox_.pop_front();
    MaybeStartRead(lock);
    return Outcome::kMessage;
  }

  // From the reactor's OnReadDone.
  void OnReadDone(bool ok) {
    std::unique_lock lock(mu_);
    read_in_flight_ = false;
    if (ok) {
      inbox_.push_back(std::move(buffer_));
      buffer_.Clear();
    } else {
      closed_ = true;
    }
    changed_.notify_all();
    MaybeStartRead(lock);
  }

  // From the reactor's OnCancel: wakes Read(), and no read starts any more.
  void Cancel() {
    std::lock_guard lock(mu_);
    cancelled_.store(true);
    changed_.notify_all();
  }

  // No read starts after this; call it before the reactor's Finish.
  void Stop() {
    std::lock_guard lock(mu_);
    stopped_ = true;
  }

  bool cancelled() const { return cancelled_.load(); }
  // Set by Cancel(): the job's JobContext::cancelled.
  const std::atomic<bool>* cancelled_flag() const { return &cancelled_; }

 private:
  // Starts the next read when the inbox has room. Unlocks `lock`.
  void MaybeStartRead(std::unique_lock<std::mutex>& lock) {
    const bool start = reading_ && !read_in_flight_ && !closed_ && !stopped_ &&
                       !cancelled_.load() && inbox_.size() < kReadAhead;
    if (start) read_in_flight_ = true;
    lock.unlock();
    if (start) start_read_(&buffer_);
  }

  const std::function<void(Request*)> start_read_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::atomic<bool> cancelled_{false};
  bool reading_ = false;  // the job asked for its first message
  bool read_in_flight_ = false;
  bool closed_ = false;  // a read failed: half-close or the call ended
  bool stopped_ = false;
  Request buffer_;  // gRPC reads into it; only while read_in_flight_
  std::deque<Request> inbox_;
};

}  // namespace pcm::server
