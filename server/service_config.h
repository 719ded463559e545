// The server's whole configuration: parsed once (flags and environment) by `pcm serve`, validated
// here, passed down by const&.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "core/base/status.h"

namespace pcm::server {

struct ServiceConfig {
  // Address to listen on, host:port; port 0 picks a free port (PcmServer::port() tells which).
  std::string listen = "0.0.0.0:50051";
  // Jobs running at once. One more is refused with RESOURCE_EXHAUSTED (no queue: the client
  // retries or another replica takes it). Each gets memory_limit / max_jobs.
  int max_jobs = 4;
  // Resident memory for jobs, in bytes, shared evenly: each job's EngineOptions::memory_limit
  // is memory_limit / max_jobs, at least 64 MiB. A job whose cloud fits its share runs in
  // memory; a larger one is cut into tiles on disk in its work dir, so the server's memory does
  // not grow with the clouds' sizes (disk does: about the input's positions, 12 B a point).
  // Default 2 GiB.
  uint64_t memory_limit = uint64_t{2} << 30;
  // Points one job may send; 0 = no limit. More is RESOURCE_EXHAUSTED (checked against the
  // header's declared count before any chunk is read, and again as chunks arrive).
  uint64_t max_points_per_job = 0;
  // Points one job may write (a Refine's target); 0 = max_points_per_job, so that one limit
  // bounds both. More is RESOURCE_EXHAUSTED before the job reads a point when the header declares
  // the count, else once the input is in, before any output.
  uint64_t max_output_points_per_job = 0;
  // Per-job work directories ("job-<n>-<pid>") live here, with the tiles of the job's engine
  // inside; any left from an earlier process are removed at start. Empty: "<system temp
  // dir>/pcm-work".
  std::string work_dir;
  // TLS: both or neither. PEM files.
  std::string tls_cert_file;
  std::string tls_key_file;
  // When set, every job call must carry "authorization: Bearer <token>", the file's first line.
  // The health and reflection services stay open (probes cannot send tokens).
  std::string auth_token_file;
  // On SIGTERM/SIGINT: running jobs get this long to finish, then they are cancelled.
  double drain_timeout_seconds = 30;
  // A job waiting this long for the client's next message ends with DEADLINE_EXCEEDED and frees
  // its slot: a client that stalls cannot hold one. 0 = wait for ever.
  double idle_timeout_seconds = 60;
  // Every connection is pinged after this long without traffic, and dropped (its calls
  // cancelled) when a ping goes this long unanswered: a client that vanished without closing
  // its connection frees its slot within twice this. 0 = no pings.
  double keepalive_seconds = 30;
  // Worker threads per job; 0 = all cores. Results do not depend on it.
  int threads = 0;
};

// INVALID_ARGUMENT naming the field, the value and what is allowed.
Status ValidateServiceConfig(const ServiceConfig& config);

// The memory one job may use: config.memory_limit / config.max_jobs (REQUIRES max_jobs >= 1).
uint64_t JobMemoryLimit(const ServiceConfig& config);

// idle_timeout_seconds, in whole milliseconds (zero: no limit).
std::chrono::milliseconds IdleLimit(const ServiceConfig& config);

// The most points one job may write: max_output_points_per_job, else max_points_per_job (0: no
// limit).
uint64_t JobOutputLimit(const ServiceConfig& config);

// The token of `path`: its first line, without surrounding white space. NOT_FOUND when the file
// cannot be read, INVALID_ARGUMENT when the token is empty.
Result<std::string> ReadTokenFile(const std::string& path);

// Reads a whole (small) file: certificates and keys. NOT_FOUND naming the path.
Result<std::string> ReadSmallFile(const std::string& path);

}  // namespace pcm::server
