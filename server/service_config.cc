#include "server/service_config.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/base/byte_size.h"
#include "core/pipeline/engine.h"

namespace pcm::server {

Status ValidateServiceConfig(const ServiceConfig& config) {
  if (config.listen.empty() || config.listen.find(':') == std::string::npos) {
    return InvalidArgumentError(
        fmt::format("--listen '{}': expected host:port, e.g. 0.0.0.0:50051", config.listen));
  }
  if (config.max_jobs < 1) {
    return InvalidArgumentError(fmt::format("--max-jobs {}: must be at least 1", config.max_jobs));
  }
  EngineOptions job_engine;
  job_engine.memory_limit = JobMemoryLimit(config);
  if (const Status share = ValidateEngineOptions(job_engine); !share.ok()) {
    return InvalidArgumentError(fmt::format(
        "--memory-limit {} over --max-jobs {} leaves each job {}: {}; raise --memory-limit or "
        "lower --max-jobs",
        FormatByteSize(config.memory_limit), config.max_jobs,
        FormatByteSize(JobMemoryLimit(config)), share.message()));
  }
  if (config.tls_cert_file.empty() != config.tls_key_file.empty()) {
    return InvalidArgumentError("--tls-cert and --tls-key go together: give both or neither");
  }
  if (!(config.drain_timeout_seconds >= 0)) {
    return InvalidArgumentError(
        fmt::format("--drain-timeout {}: must be >= 0 seconds", config.drain_timeout_seconds));
  }
  for (const auto& [flag, seconds] : {std::pair{"--idle-timeout", config.idle_timeout_seconds},
                                      std::pair{"--keepalive", config.keepalive_seconds}}) {
    if (!(seconds >= 0 && seconds <= 86'400)) {
      return InvalidArgumentError(
          fmt::format("{} {}: must be from 0 (off) to 86400 seconds", flag, seconds));
    }
  }
  if (config.threads < 0) {
    return InvalidArgumentError(
        fmt::format("--threads {}: must be >= 0 (0 = all cores)", config.threads));
  }
  return Status::Ok();
}

std::chrono::milliseconds IdleLimit(const ServiceConfig& config) {
  return std::chrono::milliseconds(std::llround(config.idle_timeout_seconds * 1000));
}

uint64_t JobOutputLimit(const ServiceConfig& config) {
  return config.max_output_points_per_job != 0 ? config.max_output_points_per_job
                                               : config.max_points_per_job;
}

uint64_t JobMemoryLimit(const ServiceConfig& config) {
  return config.memory_limit / static_cast<uint64_t>(config.max_jobs);
}

Result<std::string> ReadSmallFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

Result<std::string> ReadTokenFile(const std::string& path) {
  PCM_ASSIGN_OR_RETURN(std::string text, ReadSmallFile(path));
  const size_t end_of_line = text.find_first_of("\r\n");
  std::string token = text.substr(0, end_of_line);
  const auto first = token.find_first_not_of(" \t");
  const auto last = token.find_last_not_of(" \t");
  token = first == std::string::npos ? "" : token.substr(first, last - first + 1);
  if (token.empty()) {
    return InvalidArgumentError(fmt::format("{}: the token file's first line is empty", path));
  }
  return token;
}

}  // namespace pcm::server
