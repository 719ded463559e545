// The pcm gRPC server: the PointCloudService plus the standard health service (grpc.health.v1)
// and server reflection, over TLS or plain TCP, with graceful shutdown.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "core/base/status.h"
#include "server/service.h"
#include "server/service_config.h"

namespace pcm::server {

// The name health checks ask about, besides "" (the whole server).
inline constexpr char kServiceName[] = "pcm.v1.PointCloudService";

class PcmServer {
 public:
  // Validates `config`, reads the TLS files and the token, prepares --work-dir and listens.
  // INVALID_ARGUMENT for a bad config, NOT_FOUND for an unreadable file, UNAVAILABLE when the
  // address cannot be bound.
  static Result<std::unique_ptr<PcmServer>> Start(const ServiceConfig& config);

  ~PcmServer();  // Shutdown(0 s) unless done already
  PcmServer(const PcmServer&) = delete;
  PcmServer& operator=(const PcmServer&) = delete;

  // The bound port (the chosen one when --listen asked for port 0).
  int port() const { return port_; }
  // host:port with the bound port, e.g. "127.0.0.1:40123".
  std::string address() const;

  // Graceful shutdown: health turns NOT_SERVING, no new call is accepted, running jobs get
  // `drain` to finish and are cancelled after it (their files removed). Returns when every job
  // thread has ended. Idempotent.
  void Shutdown(std::chrono::duration<double> drain);

  int running_jobs() const { return service_->running_jobs(); }

 private:
  PcmServer() = default;

  ServiceConfig config_;
  std::unique_ptr<PointCloudServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  bool shut_down_ = false;
};

// `pcm serve`: starts the server, prints "pcm serve: listening on HOST:PORT" on stdout, waits
// for SIGTERM or SIGINT, then shuts down with config.drain_timeout_seconds and returns OK.
// REQUIRES: called before any other thread is started (it blocks both signals process-wide).
Status Serve(const ServiceConfig& config);

}  // namespace pcm::server
