// The PointCloudService: a thin adapter from gRPC streams to core jobs (docs/architecture.md). One
// callback reactor per stream, which never blocks in its callbacks; the job itself runs on a
// worker thread and pulls the client's messages as it needs them (job_reactor.h for Simplify
// and Refine, compare_reactor.h for Compare).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include <grpcpp/grpcpp.h>

#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/job_slots.h"
#include "server/service_config.h"
#include "server/work_dir.h"

namespace pcm::server {

// What every job reactor shares. Outlives the reactors (the server shuts down first).
struct JobEnvironment {
  const ServiceConfig* config = nullptr;
  std::string token;  // empty: no authentication
  JobSlots* slots = nullptr;
  WorkerThreads* workers = nullptr;
  WorkDirs* work_dirs = nullptr;
  std::atomic<uint64_t>* next_job_id = nullptr;
};

// OK when the call carries "authorization: Bearer <token>" (or no token is configured), else
// UNAUTHENTICATED. The comparison takes the same time wherever the tokens differ.
grpc::Status CheckBearerToken(const grpc::CallbackServerContext& context, const std::string& token);

class PointCloudServiceImpl final : public v1::PointCloudService::CallbackService {
 public:
  // `config` must outlive the service. `token` from --auth-token-file, or empty.
  PointCloudServiceImpl(const ServiceConfig& config, std::string token);
  ~PointCloudServiceImpl() override;

  // Creates --work-dir and sweeps what an earlier process left there.
  Status Prepare();

  grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* Simplify(
      grpc::CallbackServerContext* context) override;
  grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* Refine(
      grpc::CallbackServerContext* context) override;
  grpc::ServerReadReactor<v1::CompareRequest>* Compare(grpc::CallbackServerContext* context,
                                                       v1::CompareResponse* response) override;

  // New jobs get UNAVAILABLE from now on.
  void StartDraining() { slots_.StartDraining(); }
  // Blocks until running jobs end or the deadline passes; true when none runs.
  bool WaitIdle(std::chrono::steady_clock::time_point deadline) {
    return slots_.WaitIdle(deadline);
  }
  int running_jobs() const { return slots_.running(); }
  // Joins every job thread (after the gRPC server has shut down).
  void JoinWorkers() { workers_.JoinAll(); }
  const WorkDirs& work_dirs() const { return work_dirs_; }

 private:
  const ServiceConfig& config_;
  JobSlots slots_;
  WorkDirs work_dirs_;
  std::atomic<uint64_t> next_job_id_{1};
  WorkerThreads workers_;  // last: joined first on destruction
  JobEnvironment environment_;
};

}  // namespace pcm::server
