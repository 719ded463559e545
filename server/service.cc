#include "server/service.h"

#include "server/compare_reactor.h"
#include "server/job_reactor.h"

namespace pcm::server {

grpc::Status CheckBearerToken(const grpc::CallbackServerContext& context,
                              const std::string& token) {
  if (token.empty()) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find("authorization");
  if (found == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "this server wants a bearer token: give the client --auth-token-file");
  }
  const std::string expected = "Bearer " + token;
  const grpc::string_ref got = found->second;
  // Constant time over the expected length, whatever the first difference.
  unsigned char differ = got.size() != expected.size();
  for (size_t i = 0; i < expected.size(); ++i) {
    differ |= static_cast<unsigned char>(expected[i] ^ (i < got.size() ? got.data()[i] : 0));
  }
  if (differ != 0) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "the bearer token is not this server's (check --auth-token-file)");
  }
  return grpc::Status::OK;
}

PointCloudServiceImpl::PointCloudServiceImpl(const ServiceConfig& config, std::string token)
    : config_(config), slots_(config.max_jobs), work_dirs_(config.work_dir) {
  environment_.config = &config_;
  environment_.token = std::move(token);
  environment_.slots = &slots_;
  environment_.workers = &workers_;
  environment_.work_dirs = &work_dirs_;
  environment_.next_job_id = &next_job_id_;
}

PointCloudServiceImpl::~PointCloudServiceImpl() { workers_.JoinAll(); }

Status PointCloudServiceImpl::Prepare() { return work_dirs_.Prepare(); }

grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* PointCloudServiceImpl::Simplify(
    grpc::CallbackServerContext* context) {
  return NewJobReactor(context, JobKind::kSimplify, environment_);
}

grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* PointCloudServiceImpl::Refine(
    grpc::CallbackServerContext* context) {
  return NewJobReactor(context, JobKind::kRefine, environment_);
}

grpc::ServerReadReactor<v1::CompareRequest>* PointCloudServiceImpl::Compare(
    grpc::CallbackServerContext* context, v1::CompareResponse* response) {
  return NewCompareReactor(context, response, environment_);
}

}  // namespace pcm::server
