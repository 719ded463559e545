#include "client/remote_commands.h"

#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "client/engine_flags.h"
#include "client/flag_checks.h"
#include "client/local_job.h"
#include "client/progress_bar.h"
#include "client/refine_summary.h"
#include "client/remote.h"
#include "client/summary.h"
#include "core/io/point_file.h"
#include "server/server.h"

namespace pcm::client {
namespace {

int Fail(const Status& status) {
  spdlog::error("{}", status.ToString());
  return 1;
}

Result<RemoteOptions> ToRemoteOptions(const RemoteFlags& flags) {
  RemoteOptions options;
  options.server = flags.server;
  options.tls_ca_file = flags.tls_ca_file;
  options.timeout_seconds = flags.timeout_seconds;
  if (!flags.auth_token_file.empty()) {
    PCM_ASSIGN_OR_RETURN(options.auth_token, server::ReadTokenFile(flags.auth_token_file));
  }
  return options;
}

}  // namespace

void AddRemoteFlags(CLI::App& command, RemoteFlags& flags, bool server_required) {
  auto* server = command.add_option(
      "--server", flags.server,
      "Run on this pcm server (host:port, or dns:///name:port for round-robin over replicas)");
  if (server_required) server->required();
  command.add_option("--tls-ca", flags.tls_ca_file,
                     "PEM CA certificate: talk TLS and check the server against it");
  command.add_option("--auth-token-file", flags.auth_token_file,
                     "File whose first line is the server's bearer token");
  command
      .add_option("--timeout", flags.timeout_seconds, "Deadline of the call in seconds (0: none)")
      ->capture_default_str();
}

void AddUploadFlags(CLI::App& command, RemoteFlags& flags) {
  command.add_option("--upload-precision", flags.upload_precision,
                     "With --server: send the input as .pcmz with positions on this grid step, "
                     "in the cloud's units (lossless for a cloud on that grid)");
}

namespace {

// What the call sends: a .pcmz input as it is, else the source's points (coded on the client
// with --upload-precision).
Result<RemoteInput> InputFor(const std::string& input, PointSource& source,
                             const RemoteFlags& flags) {
  RemoteInput sent;
  if (!source.info().format.starts_with("pcmz ")) {
    sent.source = &source;
    sent.upload_precision = flags.upload_precision;
    return sent;
  }
  if (flags.upload_precision) {
    return InvalidArgumentError("--upload-precision: " + input +
                                " is .pcmz already, and is sent as it is");
  }
  sent.pcmz_file = input;
  return sent;
}

// Where the answer goes: a .pcmz output as the server codes it, else through the PLY writer.
RemoteOutput OutputFor(const std::string& output, const OutputFlags& flags, bool pcmz) {
  RemoteOutput answer;
  if (pcmz) {
    answer.pcmz_file = output;
    answer.pcmz = PcmzCodingOf(flags);
  } else {
    answer.open_sink = SinkTo(output, flags);
  }
  return answer;
}

nlohmann::json TransferJson(const std::string& server, const TransferStats& t) {
  return {{"server", server},
          {"bytes_sent", t.bytes_sent},
          {"bytes_received", t.bytes_received},
          {"upload", t.pcmz_upload ? "pcmz" : "chunks"},
          {"download", t.pcmz_output ? "pcmz" : "chunks"},
          {"seconds_to_first_chunk", t.seconds_to_first_chunk},
          {"seconds_total", t.seconds_total}};
}

// One remote job as the CLI runs it: `call(remote options, input, output, progress)` streams
// it; the summary is printed with `json_of` or `text_of`, plus the transfer figures.
template <typename Call, typename JsonOf, typename TextOf>
int RunRemoteJob(const char* command, const std::string& input, const std::string& output,
                 const OutputFlags& output_flags, ReadOptions read, bool json,
                 const RemoteFlags& flags, Call call, JsonOf json_of, TextOf text_of) {
  auto remote = ToRemoteOptions(flags);
  if (!remote.ok()) return Fail(remote.status());
  const Result<bool> pcmz = WritesPcmz(output, output_flags);
  if (!pcmz.ok()) return UsageFailure(pcmz.status());
  auto source = OpenPointFile(input, read);
  if (!source.ok()) return Fail(source.status());
  const Result<RemoteInput> sent = InputFor(input, **source, flags);
  if (!sent.ok()) return Fail(sent.status());
  if (const Status writable = CheckOutputPath(output); !writable.ok()) return Fail(writable);
  ProgressBar bar(!json);
  auto result = call(*remote, *sent, OutputFor(output, output_flags, *pcmz),
                     [&](const Progress& p) { bar.Update(p); });
  if (!result.ok()) return Fail(result.status().WithContext(input));
  const TransferStats& t = result->transfer;
  if (json) {
    nlohmann::json j = json_of(result->summary);
    j["remote"] = TransferJson(flags.server, t);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("pcm {}: {} -> {} (on {})\n", command, input, output, flags.server)
              << text_of(result->summary)
              << fmt::format("  transfer       {:.2f} s, {:.1f} MB sent, {:.1f} MB received\n",
                             t.seconds_total, t.bytes_sent / 1e6, t.bytes_received / 1e6);
  }
  if (!result->summary.stats.target_reached) spdlog::warn("{}", result->summary.stats.shortfall);
  return 0;
}

}  // namespace

int RunRemoteSimplify(const std::string& input, const std::string& output,
                      const OutputFlags& output_flags, const SimplifyOptions& options, int threads,
                      bool json, const RemoteFlags& flags) {
  return RunRemoteJob(
      "simplify", input, output, output_flags, ReadOptions{.read_normals = false}, json, flags,
      [&](const RemoteOptions& remote, const RemoteInput& sent, const RemoteOutput& answer,
          const auto& progress) {
        return RemoteSimplify(remote, sent, options, answer, progress, threads);
      },
      SummaryJson, SummaryText);
}

int RunRemoteRefine(const std::string& input, const std::string& output,
                    const OutputFlags& output_flags, const RefineOptions& options, int threads,
                    bool json, const RemoteFlags& flags) {
  return RunRemoteJob(
      "refine", input, output, output_flags, ReadOptions{}, json, flags,
      [&](const RemoteOptions& remote, const RemoteInput& sent, const RemoteOutput& answer,
          const auto& progress) {
        return RemoteRefine(remote, sent, options, answer, progress, threads);
      },
      RefineJson, RefineText);
}

int RunRemoteCompare(const std::string& original, const std::string& test, const std::string& mesh,
                     CompareMode mode, bool json, const RemoteFlags& flags) {
  auto remote = ToRemoteOptions(flags);
  if (!remote.ok()) return Fail(remote.status());
  auto original_source = OpenPointFile(original);
  if (!original_source.ok()) return Fail(original_source.status());
  auto test_source = OpenPointFile(test);
  if (!test_source.ok()) return Fail(test_source.status());
  auto result = RemoteCompare(*remote, **original_source, **test_source, mesh, mode);
  if (!result.ok()) return Fail(result.status());
  if (json) {
    std::cout << result->report_json << "\n";
  } else {
    std::cout << fmt::format("pcm compare: {} against {}\n", test, original) << result->report_text;
  }
  return 0;
}

ServiceCommands::ServiceCommands(CLI::App& app) {
  server::ServiceConfig& c = config_;
  serve_ = app.add_subcommand("serve", "Run the pcm gRPC server until SIGTERM or SIGINT");
  serve_->add_option("--listen", c.listen, "Address to listen on (port 0: any free port)")
      ->envname("PCM_LISTEN")
      ->capture_default_str();
  serve_->add_option("--max-jobs", c.max_jobs, "Jobs at once; more get RESOURCE_EXHAUSTED")
      ->envname("PCM_MAX_JOBS")
      ->capture_default_str();
  serve_
      ->add_option("--max-points-per-job", c.max_points_per_job,
                   "Points a job may send (0: no limit); more get RESOURCE_EXHAUSTED")
      ->envname("PCM_MAX_POINTS_PER_JOB")
      ->capture_default_str();
  serve_
      ->add_option("--max-output-points-per-job", c.max_output_points_per_job,
                   "Points a job may write (0: as --max-points-per-job); more get "
                   "RESOURCE_EXHAUSTED")
      ->envname("PCM_MAX_OUTPUT_POINTS_PER_JOB")
      ->capture_default_str();
  AddByteSizeOption(*serve_, "--memory-limit", c.memory_limit,
                    "Memory for jobs, shared evenly by --max-jobs: bytes, or with a K, M or G "
                    "suffix (powers of 1024); a job whose cloud does not fit its share is tiled "
                    "on disk",
                    "2G")
      ->envname("PCM_MEMORY_LIMIT");
  serve_
      ->add_option("--work-dir", c.work_dir, "Per-job work directories (default: $TMPDIR/pcm-work)")
      ->envname("PCM_WORK_DIR");
  serve_->add_option("--tls-cert", c.tls_cert_file, "PEM certificate chain: serve TLS")
      ->envname("PCM_TLS_CERT");
  serve_->add_option("--tls-key", c.tls_key_file, "PEM private key of --tls-cert")
      ->envname("PCM_TLS_KEY");
  serve_
      ->add_option("--auth-token-file", c.auth_token_file,
                   "Require 'authorization: Bearer <first line of this file>' on job calls")
      ->envname("PCM_AUTH_TOKEN_FILE");
  serve_
      ->add_option("--drain-timeout", c.drain_timeout_seconds,
                   "Seconds running jobs get to finish after SIGTERM/SIGINT")
      ->envname("PCM_DRAIN_TIMEOUT")
      ->capture_default_str();
  serve_
      ->add_option("--idle-timeout", c.idle_timeout_seconds,
                   "Seconds a job waits for the client's next message before it ends with "
                   "DEADLINE_EXCEEDED (0: for ever)")
      ->envname("PCM_IDLE_TIMEOUT")
      ->capture_default_str();
  serve_
      ->add_option("--keepalive", c.keepalive_seconds,
                   "Seconds without traffic before a connection is pinged, and an unanswered ping "
                   "drops it (0: no pings)")
      ->envname("PCM_KEEPALIVE")
      ->capture_default_str();
  AddThreadsOption(*serve_, c.threads, "Worker threads per job (0 = all cores)")
      ->envname("PCM_THREADS");

  health_ = app.add_subcommand("health", "Ask a pcm server's health service; exit 0 if SERVING");
  AddRemoteFlags(*health_, health_flags_, /*server_required=*/true);
  health_->add_option("--service", health_service_,
                      "Service to ask about (default: the whole server)");
}

bool ServiceCommands::selected() const { return serve_->parsed() || health_->parsed(); }

int ServiceCommands::Run() {
  if (serve_->parsed()) {
    const Status status = server::Serve(config_);
    return status.ok() ? 0 : Fail(status);
  }
  auto remote = ToRemoteOptions(health_flags_);
  if (!remote.ok()) return Fail(remote.status());
  auto health = CheckHealth(*remote, health_service_);
  if (!health.ok()) return Fail(health.status());
  std::cout << *health << "\n";
  return *health == "SERVING" ? 0 : 1;
}

}  // namespace pcm::client
