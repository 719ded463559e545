// The CLI's service side: `pcm serve`, `pcm health`, and `pcm simplify|refine|compare --server
// ADDR`.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "client/output_flags.h"
#include "core/compare/compare.h"
#include "core/refine/refine.h"
#include "core/simplify/simplify.h"
#include "server/service_config.h"

namespace pcm::client {

// --server, --tls-ca, --auth-token-file and --timeout, shared by the remote-capable commands;
// --upload-precision, for the commands that upload a dense cloud.
struct RemoteFlags {
  std::string server;
  std::string tls_ca_file;
  std::string auth_token_file;
  double timeout_seconds = 0;
  std::optional<double> upload_precision;  // send the input as .pcmz on this grid
};
void AddRemoteFlags(CLI::App& command, RemoteFlags& flags, bool server_required);
// Adds --upload-precision.
void AddUploadFlags(CLI::App& command, RemoteFlags& flags);

// `pcm simplify IN OUT --server ADDR`: streams IN to the server (a .pcmz file as it is, else
// its points as float chunks, or coded as .pcmz with --upload-precision) and writes OUT with the
// same writer as the local run (a .pcmz output as the server coded it); prints the same summary
// (JSON adds a "remote" object with the transfer figures). Returns the exit code.
int RunRemoteSimplify(const std::string& input, const std::string& output,
                      const OutputFlags& output_flags, const SimplifyOptions& options, int threads,
                      bool json, const RemoteFlags& flags);

// `pcm refine IN OUT --server ADDR`, the same way.
int RunRemoteRefine(const std::string& input, const std::string& output,
                    const OutputFlags& output_flags, const RefineOptions& options, int threads,
                    bool json, const RemoteFlags& flags);

// `pcm compare ORIGINAL TEST --server ADDR`: streams both clouds (and the mesh, when not empty)
// to the server and prints its report exactly as the local run prints it (JSON or text; only
// the timings differ). Returns the exit code.
int RunRemoteCompare(const std::string& original, const std::string& test, const std::string& mesh,
                     CompareMode mode, bool json, const RemoteFlags& flags);

// Registers `serve` and `health` on the app.
class ServiceCommands {
 public:
  explicit ServiceCommands(CLI::App& app);
  // True when `serve` or `health` was parsed; Run() then gives the exit code.
  bool selected() const;
  int Run();

 private:
  CLI::App* serve_ = nullptr;
  CLI::App* health_ = nullptr;
  server::ServiceConfig config_;
  RemoteFlags health_flags_;
  std::string health_service_;
};

}  // namespace pcm::client
