#include "server/job_support.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "server/wire.h"

namespace pcm::server {

grpc::Status AdmitJob(const grpc::CallbackServerContext& context, const JobEnvironment& env,
                      uint64_t job_id, const std::string& peer, const char* kind) {
  grpc::Status refused = CheckBearerToken(context, env.token);
  if (refused.ok()) refused = wire::ToGrpcStatus(env.slots->Acquire());
  if (!refused.ok()) {
    spdlog::warn("job {} {} {}: refused: {}", job_id, peer, kind, refused.error_message());
  }
  return refused;
}

int JobThreads(const ServiceConfig& config, uint32_t requested) {
  const int limit = config.threads > 0
                        ? config.threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return requested == 0 ? limit : std::min(limit, static_cast<int>(requested));
}

Status StoppedStatus(bool draining, std::chrono::system_clock::time_point deadline,
                     std::chrono::system_clock::time_point now) {
  if (draining) {
    return UnavailableError(
        "the server is shutting down and the drain timeout passed; the job was stopped");
  }
  if (deadline <= now + kDeadlineSlack) {
    return {StatusCode::kDeadlineExceeded, "the job's deadline passed; its work was stopped"};
  }
  return CancelledError(
      "the call was cancelled (the client went away, or the server is shutting down); the "
      "job's work was stopped");
}

Status StoppedStatus(const JobEnvironment& env, const grpc::CallbackServerContext& context) {
  return StoppedStatus(env.slots->draining(), context.deadline(), std::chrono::system_clock::now());
}

Status IdleStatus(const ServiceConfig& config) {
  return {StatusCode::kDeadlineExceeded,
          fmt::format("no message from the client for {} s (--idle-timeout): the job was stopped",
                      config.idle_timeout_seconds)};
}

Status FinalStatus(Status status, bool call_ended, const JobEnvironment& env,
                   const grpc::CallbackServerContext& context) {
  const StatusCode code = status.code();
  if (call_ended && (code == StatusCode::kOk || code == StatusCode::kCancelled ||
                     code == StatusCode::kInvalidArgument)) {
    return StoppedStatus(env, context);
  }
  return status;
}

void LogJobEnd(uint64_t job_id, const std::string& peer, const char* kind,
               const std::string& details, double seconds, const Status& status) {
  const auto level = status.ok() ? spdlog::level::info : spdlog::level::warn;
  spdlog::log(level, "job {} {} {} {}, {:.2f} s: {}", job_id, peer, kind, details, seconds,
              status.ToString());
}

}  // namespace pcm::server
