// The client side of the pcm service: streams a cloud to a server's Simplify or Refine (as float
// chunks, coded as .pcmz, or a .pcmz file as it is) and writes the answer through the caller's
// sink (the same writer as a local run, so the output file is byte-identical) or, coded as .pcmz
// by the server, to a file unchanged; streams two clouds (and a mesh) to its Compare, and asks a
// server's health service.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/compare/compare.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_stream.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"

namespace pcm::client {

struct RemoteOptions {
  // A gRPC target: "host:port", or "dns:///name:port" to spread jobs over a headless service's
  // replicas (round_robin is then the load-balancing policy).
  std::string server;
  // PEM file of the CA that signed the server's certificate; empty: plain TCP.
  std::string tls_ca_file;
  // Sent as "authorization: Bearer <token>" when not empty.
  std::string auth_token;
  // Deadline of the whole call in seconds; 0: none. When it passes, the server stops the job
  // and the call ends with DEADLINE_EXCEEDED.
  double timeout_seconds = 0;
};

// A channel to `options.server` with pcm's message limits, TLS when a CA is given.
// NOT_FOUND when the CA file cannot be read.
Result<std::shared_ptr<grpc::Channel>> MakeChannel(const RemoteOptions& options);

// What the transfer cost, measured on the client.
struct TransferStats {
  uint64_t bytes_sent = 0;            // serialized request messages (HTTP/2 framing not counted)
  uint64_t bytes_received = 0;        // serialized response messages
  double seconds_to_first_chunk = 0;  // from the call's start to the first output chunk or
                                      // .pcmz piece (0: none)
  double seconds_total = 0;
  bool pcmz_upload = false;  // the cloud went up as .pcmz
  bool pcmz_output = false;  // the answer came down as .pcmz
};

// What a Simplify or Refine call sends up: a source, or a .pcmz file.
struct RemoteInput {
  // The cloud, sent as float chunks of 65,536 points. Not used with pcmz_file.
  PointSource* source = nullptr;
  // Set: the source's points go up coded as .pcmz on a grid of this step instead (positions
  // rounded to it, in Morton order within each block of 65,536 points): several times smaller,
  // and the same points for a cloud already on that grid and in that order.
  std::optional<double> upload_precision;
  // Not empty: this .pcmz file's bytes go up as they are, in pieces of 1 MiB (nothing is decoded
  // on the client); the server reads them as it would read the file.
  std::string pcmz_file;
};

// Where a Simplify or Refine call's answer goes.
struct RemoteOutput {
  // The points, received as float chunks, written through the sink this opens. Not used with
  // pcmz_file.
  SinkFactory open_sink;
  // Not empty: the server codes the output as .pcmz with `pcmz`, and its pieces are written to
  // this file unchanged (PcmzFrameWriter): the bytes the local run writes with the same coding.
  std::string pcmz_file;
  PcmzCoding pcmz;
};

// A source sent as float chunks; an answer written through a sink.
inline RemoteInput ChunksOf(PointSource& source) {
  RemoteInput input;
  input.source = &source;
  return input;
}
inline RemoteOutput IntoSink(SinkFactory open_sink) {
  RemoteOutput output;
  output.open_sink = std::move(open_sink);
  return output;
}

struct RemoteSimplifyResult {
  SimplifyJobSummary summary;  // the server's, timings measured there
  TransferStats transfer;
};

// Streams `input` (positions only) to the server's Simplify with `options`, opens the output
// when the server sends the output header, writes each output chunk or piece, and commits it
// only when the server ends the call with OK. `on_progress` (may be empty) hears the server's
// progress, on the calling thread. `threads`: the job's threads, 0 = the server's own.
// Errors: the source's or the input file's own; INVALID_ARGUMENT for an upload_precision that is
// not a positive number; the sink's or the output file's; the server's status with its code and
// message (UNAUTHENTICATED, which core has no code for, becomes UNKNOWN with the name in the
// message); UNAVAILABLE when the server cannot be reached.
Result<RemoteSimplifyResult> RemoteSimplify(const RemoteOptions& remote, const RemoteInput& input,
                                            const SimplifyOptions& options,
                                            const RemoteOutput& output,
                                            const std::function<void(const Progress&)>& on_progress,
                                            int threads = 0);

struct RemoteRefineResult {
  RefineJobSummary summary;  // the server's, timings measured there
  TransferStats transfer;
};

// The same for the server's Refine. Sends the planes the source has (refine needs normals: open
// the file with read_normals = true).
Result<RemoteRefineResult> RemoteRefine(const RemoteOptions& remote, const RemoteInput& input,
                                        const RefineOptions& options, const RemoteOutput& output,
                                        const std::function<void(const Progress&)>& on_progress,
                                        int threads = 0);

struct RemoteCompareResult {
  std::string report_json;  // as `pcm compare --json` prints it, without the final newline
  std::string report_text;  // as `pcm compare` prints it after its first line (the file names)
  TransferStats transfer;   // no output chunks: seconds_to_first_chunk stays 0
};

// Streams a comparison to the server's Compare: the mesh file at `mesh_path` (empty: none) in
// pieces of 1 MiB, then every chunk of `original`, then every chunk of `test`, each with the
// planes its source has (open them as `pcm compare` does: OpenPointFile(path)). The report is
// the one a local Compare(original, test, mesh, {.mode = mode}) gives, but for its timings.
// Errors: the sources' own; the mesh file's (NOT_FOUND naming it; INVALID_ARGUMENT when it is
// neither OFF nor PLY, by its first bytes or its extension); the server's status as for
// RemoteSimplify (a mesh it cannot read is INVALID_ARGUMENT with the reader's message).
Result<RemoteCompareResult> RemoteCompare(const RemoteOptions& remote, PointSource& original,
                                          PointSource& test, const std::string& mesh_path,
                                          CompareMode mode);

// Asks grpc.health.v1.Health/Check about `service` ("" = the whole server): "SERVING",
// "NOT_SERVING", ... The call's error when there is no answer (within 5 s unless
// remote.timeout_seconds says otherwise).
Result<std::string> CheckHealth(const RemoteOptions& remote, const std::string& service);

}  // namespace pcm::client
