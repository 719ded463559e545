#include "server/server.h"

#include <signal.h>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include "core/base/byte_size.h"
#include "server/wire.h"

namespace pcm::server {
namespace {

Result<std::shared_ptr<grpc::ServerCredentials>> Credentials(const ServiceConfig& config) {
  if (config.tls_cert_file.empty()) return grpc::InsecureServerCredentials();
  PCM_ASSIGN_OR_RETURN(std::string cert, ReadSmallFile(config.tls_cert_file));
  PCM_ASSIGN_OR_RETURN(std::string key, ReadSmallFile(config.tls_key_file));
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  return grpc::SslServerCredentials(options);
}

}  // namespace

Result<std::unique_ptr<PcmServer>> PcmServer::Start(const ServiceConfig& config) {
  PCM_RETURN_IF_ERROR(ValidateServiceConfig(config));
  std::string token;
  if (!config.auth_token_file.empty()) {
    PCM_ASSIGN_OR_RETURN(token, ReadTokenFile(config.auth_token_file));
  }
  PCM_ASSIGN_OR_RETURN(std::shared_ptr<grpc::ServerCredentials> credentials, Credentials(config));

  std::unique_ptr<PcmServer> server(new PcmServer());
  server->config_ = config;
  server->service_ = std::make_unique<PointCloudServiceImpl>(server->config_, std::move(token));
  PCM_RETURN_IF_ERROR(server->service_->Prepare());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.listen, credentials, &server->port_);
  builder.SetMaxReceiveMessageSize(wire::kMaxMessageBytes);
  builder.SetMaxSendMessageSize(wire::kMaxMessageBytes);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, wire::kStreamWindowBytes);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, wire::kMaxFrameBytes);
  if (config.keepalive_seconds > 0) {
    const int keepalive_ms = static_cast<int>(std::lround(config.keepalive_seconds * 1000));
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, keepalive_ms);
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, keepalive_ms);
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // pings while idle
  }
  builder.RegisterService(server->service_.get());
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || server->port_ == 0) {
    return UnavailableError(fmt::format("cannot listen on {}", config.listen));
  }
  grpc::HealthCheckServiceInterface* health = server->server_->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus(kServiceName, true);
  auto points = [](uint64_t limit) {
    return limit == 0 ? std::string("any number of") : std::to_string(limit);
  };
  spdlog::info(
      "listening on {} ({}; max {} jobs of {} memory, {} points in and {} out a job; work dir {})",
      server->address(), config.tls_cert_file.empty() ? "plain TCP" : "TLS", config.max_jobs,
      FormatByteSize(JobMemoryLimit(config)), points(config.max_points_per_job),
      points(JobOutputLimit(config)), server->service_->work_dirs().root().string());
  return server;
}

PcmServer::~PcmServer() { Shutdown(std::chrono::seconds(0)); }

std::string PcmServer::address() const {
  const size_t colon = config_.listen.rfind(':');
  return fmt::format("{}:{}", config_.listen.substr(0, colon), port_);
}

void PcmServer::Shutdown(std::chrono::duration<double> drain) {
  if (shut_down_) return;
  shut_down_ = true;
  service_->StartDraining();
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  health->SetServingStatus(false);
  const int running = service_->running_jobs();
  if (running > 0) {
    spdlog::info("shutting down: {} running jobs get {:.1f} s to finish", running, drain.count());
  }
  server_->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::duration_cast<std::chrono::system_clock::duration>(drain));
  server_->Wait();
  service_->JoinWorkers();
  spdlog::info("shut down");
}

Status Serve(const ServiceConfig& config) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  // Blocked here, so in every thread gRPC and TBB start later; sigwait below takes them.
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmServer> server, PcmServer::Start(config));
  std::printf("pcm serve: listening on %s\n", server->address().c_str());
  std::fflush(stdout);
  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("{}: draining", received == SIGTERM ? "SIGTERM" : "SIGINT");
  server->Shutdown(std::chrono::duration<double>(config.drain_timeout_seconds));
  return Status::Ok();
}

}  // namespace pcm::server
