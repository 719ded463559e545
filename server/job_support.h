// What every job reactor (Simplify, Refine, Compare) does the same way: admission, threads, the
// status a job ends with when its call ended under it, and the one log line per job.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include <grpcpp/grpcpp.h>

#include "core/base/status.h"
#include "server/read_ahead.h"
#include "server/service.h"

namespace pcm::server {

// Checks the bearer token, then takes a job slot (JobSlots::Acquire). OK: the job runs and must
// Release() the slot when it ends. Otherwise UNAUTHENTICATED, RESOURCE_EXHAUSTED or UNAVAILABLE,
// logged, to finish the call with before anything is read.
grpc::Status AdmitJob(const grpc::CallbackServerContext& context, const JobEnvironment& env,
                      uint64_t job_id, const std::string& peer, const char* kind);

// Worker threads of a job that asks for `requested` (0: the server's own --threads); never more
// than the server's limit.
int JobThreads(const ServiceConfig& config, uint32_t requested);

// Why a job stopped when its call ended: UNAVAILABLE when the server drains, DEADLINE_EXCEEDED
// when the deadline passed or was less than kDeadlineSlack away, else CANCELLED (the client went
// away). The slack: the server's copy of the deadline runs from when the header arrived, the
// client's from before it sent it, so a client whose deadline fires cancels the call a network
// latency before the server's deadline passes.
inline constexpr std::chrono::milliseconds kDeadlineSlack{1000};
Status StoppedStatus(bool draining, std::chrono::system_clock::time_point deadline,
                     std::chrono::system_clock::time_point now);
Status StoppedStatus(const JobEnvironment& env, const grpc::CallbackServerContext& context);

// The status a job's call ends with. When the call ended (`call_ended`), OK, CANCELLED and
// INVALID_ARGUMENT (a stream broken off) mean the call's end, not the input: StoppedStatus.
Status FinalStatus(Status status, bool call_ended, const JobEnvironment& env,
                   const grpc::CallbackServerContext& context);

// DEADLINE_EXCEEDED naming --idle-timeout: the client sent nothing for that long.
Status IdleStatus(const ServiceConfig& config);

// A job's read of the next message through `reads`: true with it, false when the client
// half-closed; StoppedStatus when the call ended (cancelled, deadline, drain); IdleStatus when
// nothing came for --idle-timeout.
template <typename Request>
Result<bool> ReadForJob(ReadAhead<Request>& reads, Request* request, const JobEnvironment& env,
                        const grpc::CallbackServerContext& context) {
  using Outcome = typename ReadAhead<Request>::Outcome;
  const Outcome outcome = reads.Read(request, IdleLimit(*env.config));
  if (outcome == Outcome::kMessage) return true;
  if (outcome == Outcome::kIdle) return IdleStatus(*env.config);
  if (outcome == Outcome::kClosed && !reads.cancelled() && !context.IsCancelled()) return false;
  return StoppedStatus(env, context);
}

// "job <id> <peer> <kind> <details>, <seconds> s: <status>": info when OK, else warn.
void LogJobEnd(uint64_t job_id, const std::string& peer, const char* kind,
               const std::string& details, double seconds, const Status& status);

}  // namespace pcm::server
