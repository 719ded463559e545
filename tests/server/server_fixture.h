// Helpers for the server tests: a real server on 127.0.0.1 (port 0), raw streams for crafted
// messages, and local and remote runs of the same job.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "client/remote.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/server.h"
#include "tests/support/test_support.h"

namespace pcm::testing {

// A PcmServer on 127.0.0.1 with a free port; its work dir is a fresh scratch directory unless
// the config names one.
class TestServer {
 public:
  explicit TestServer(server::ServiceConfig config = {});
  server::PcmServer& server() { return *server_; }
  std::string address() const { return server_->address(); }
  const std::filesystem::path& work_dir() const { return work_dir_; }
  // Entries in the work dir (job directories).
  size_t WorkDirEntries() const;
  // Waits up to `seconds` for the work dir to hold `entries` entries; true when it does.
  bool WaitForWorkDirEntries(size_t entries, double seconds) const;
  client::RemoteOptions Remote() const;

 private:
  ScratchDir scratch_;
  std::filesystem::path work_dir_;
  std::unique_ptr<server::PcmServer> server_;
};

v1::JobRequest HeaderRequest(std::optional<uint64_t> point_count, double rate = 0.1);
v1::JobRequest ChunkRequest(std::span<const Vec3f> positions);
v1::JobRequest EndRequest();

// Sends `requests` on a Simplify stream (stopping at the first failed write), half-closes, reads
// every response and returns the call's status. `metadata` is added to the call.
grpc::Status SendRaw(const std::string& address, const std::vector<v1::JobRequest>& requests,
                     std::vector<v1::JobResponse>* responses = nullptr,
                     const std::vector<std::pair<std::string, std::string>>& metadata = {});

// Expects `status` to have `code` and a message containing `words`, and the server's work dir to
// come down to `jobs_left_running` entries within a second (no job leaves its files behind).
void ExpectRefusal(const grpc::Status& status, grpc::StatusCode code, const std::string& words,
                   const TestServer& server, size_t jobs_left_running = 0);

// Sends a good Simplify of 4,000 points of fandisk to `server` and expects its summary: the
// server still serves (a slot is free).
void ExpectGoodSimplify(const TestServer& server);

// Samples tests/data/<model> at `count` points into <dir>/<file> (binary PLY with normals),
// moved by `origin` (then written as double x y z).
std::string WriteSampledModel(const ScratchDir& dir, const std::string& model, size_t count,
                              const std::string& file, const Vec3d& origin = Vec3d::Zero());

// The CLI's two paths: `pcm simplify IN OUT` in process, and with --server.
Result<SimplifyJobSummary> SimplifyLocally(const std::string& input, const std::string& output,
                                           const SimplifyOptions& options);
Result<client::RemoteSimplifyResult> SimplifyRemotely(const client::RemoteOptions& remote,
                                                      const std::string& input,
                                                      const std::string& output,
                                                      const SimplifyOptions& options);

// And `pcm refine IN OUT`, with the input's normals and features.
Result<RefineJobSummary> RefineLocally(const std::string& input, const std::string& output,
                                       const RefineOptions& options);
Result<client::RemoteRefineResult> RefineRemotely(const client::RemoteOptions& remote,
                                                  const std::string& input,
                                                  const std::string& output,
                                                  const RefineOptions& options);

}  // namespace pcm::testing
