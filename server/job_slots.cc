#include "server/job_slots.h"

#include <fmt/format.h>

namespace pcm::server {

Status JobSlots::Acquire() {
  std::lock_guard lock(mu_);
  if (draining_) {
    return UnavailableError("the server is shutting down; send the job to another replica");
  }
  if (running_ >= max_jobs_) {
    return ResourceExhaustedError(
        fmt::format("the server runs {} jobs already, its limit (--max-jobs {}); retry later",
                    running_, max_jobs_));
  }
  ++running_;
  return Status::Ok();
}

void JobSlots::Release() {
  std::lock_guard lock(mu_);
  --running_;
  if (running_ == 0) idle_.notify_all();
}

void JobSlots::StartDraining() {
  std::lock_guard lock(mu_);
  draining_ = true;
}

int JobSlots::running() const {
  std::lock_guard lock(mu_);
  return running_;
}

bool JobSlots::draining() const {
  std::lock_guard lock(mu_);
  return draining_;
}

bool JobSlots::WaitIdle(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(mu_);
  return idle_.wait_until(lock, deadline, [&] { return running_ == 0; });
}

void WorkerThreads::Start(std::function<void()> work) {
  std::lock_guard lock(mu_);
  JoinFinished();
  running_.emplace_back();
  auto self = std::prev(running_.end());
  *self = std::thread([this, self, work = std::move(work)] {
    work();
    std::lock_guard done_lock(mu_);
    finished_.push_back(self);
    changed_.notify_all();
  });
}

void WorkerThreads::JoinFinished() {
  for (auto it : finished_) {
    it->join();
    running_.erase(it);
  }
  finished_.clear();
}

void WorkerThreads::JoinAll() {
  std::unique_lock lock(mu_);
  changed_.wait(lock, [&] { return finished_.size() == running_.size(); });
  JoinFinished();
}

}  // namespace pcm::server
