#include "tests/server/server_fixture.h"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
#include "server/wire.h"
#include "tests/support/models.h"

namespace pcm::testing {

TestServer::TestServer(server::ServiceConfig config) {
  config.listen = "127.0.0.1:0";
  if (config.work_dir.empty()) config.work_dir = (scratch_.path() / "work").string();
  work_dir_ = config.work_dir;
  auto started = server::PcmServer::Start(config);
  if (!started.ok()) {
    ADD_FAILURE() << started.status().ToString();
    throw std::runtime_error("server did not start");
  }
  server_ = std::move(started).value();
}

size_t TestServer::WorkDirEntries() const {
  size_t n = 0;
  std::error_code ignored;
  for (auto it = std::filesystem::directory_iterator(work_dir_, ignored);
       it != std::filesystem::directory_iterator(); it.increment(ignored)) {
    ++n;
  }
  return n;
}

bool TestServer::WaitForWorkDirEntries(size_t entries, double seconds) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (WorkDirEntries() != entries) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

client::RemoteOptions TestServer::Remote() const {
  client::RemoteOptions remote;
  remote.server = address();
  return remote;
}

v1::JobRequest HeaderRequest(std::optional<uint64_t> point_count, double rate) {
  v1::JobRequest request;
  v1::JobHeader* header = request.mutable_header();
  if (point_count) header->mutable_cloud()->set_point_count(*point_count);
  header->mutable_cloud()->set_format("test");
  header->mutable_simplify()->set_rate(rate);
  return request;
}

v1::JobRequest ChunkRequest(std::span<const Vec3f> positions) {
  v1::JobRequest request;
  request.mutable_chunk()->set_positions(
      std::string(reinterpret_cast<const char*>(positions.data()), positions.size_bytes()));
  return request;
}

v1::JobRequest EndRequest() {
  v1::JobRequest request;
  request.mutable_end();
  return request;
}

void ExpectGoodSimplify(const TestServer& server) {
  SampledModel model = SampleModel("fandisk.off", 4'000, 11);
  const auto& positions = model.samples.points.positions();
  std::vector<v1::JobResponse> responses;
  const grpc::Status good = SendRaw(
      server.address(),
      {HeaderRequest(4'000), ChunkRequest({positions.data(), positions.size()}), EndRequest()},
      &responses);
  ASSERT_TRUE(good.ok()) << good.error_message();
  ASSERT_FALSE(responses.empty());
  EXPECT_TRUE(responses.back().has_simplify_summary());
}

void ExpectRefusal(const grpc::Status& status, grpc::StatusCode code, const std::string& words,
                   const TestServer& server, size_t jobs_left_running) {
  EXPECT_EQ(status.error_code(), code) << status.error_message();
  EXPECT_NE(status.error_message().find(words), std::string::npos)
      << "message: " << status.error_message() << "\nexpected to contain: " << words;
  EXPECT_TRUE(server.WaitForWorkDirEntries(jobs_left_running, 1.0))
      << "a job left its work dir behind";
}

grpc::Status SendRaw(const std::string& address, const std::vector<v1::JobRequest>& requests,
                     std::vector<v1::JobResponse>* responses,
                     const std::vector<std::pair<std::string, std::string>>& metadata) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  for (const auto& [key, value] : metadata) context.AddMetadata(key, value);
  auto stream = stub->Simplify(&context);
  for (const v1::JobRequest& request : requests) {
    if (!stream->Write(request)) break;
  }
  stream->WritesDone();
  v1::JobResponse response;
  while (stream->Read(&response)) {
    if (responses) responses->push_back(response);
  }
  return stream->Finish();
}

std::string WriteSampledModel(const ScratchDir& dir, const std::string& model, size_t count,
                              const std::string& file, const Vec3d& origin) {
  SampledModel sampled = SampleModel(model, count);
  const std::string path = dir.File(file);
  const Status written = WritePlyFile(path, sampled.samples.points, {}, origin);
  EXPECT_TRUE(written.ok()) << written.ToString();
  return path;
}

namespace {

SinkFactory PlySink(const std::string& output) {
  return [output](const OutputHeader& header) {
    return OpenPlyWriter(
        output,
        PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
  };
}

}  // namespace

Result<SimplifyJobSummary> SimplifyLocally(const std::string& input, const std::string& output,
                                           const SimplifyOptions& options) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(input, ReadOptions{.read_normals = false}));
  return RunSimplifyJob(*source, PlySink(output), options);
}

Result<client::RemoteSimplifyResult> SimplifyRemotely(const client::RemoteOptions& remote,
                                                      const std::string& input,
                                                      const std::string& output,
                                                      const SimplifyOptions& options) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(input, ReadOptions{.read_normals = false}));
  return client::RemoteSimplify(remote, client::ChunksOf(*source), options,
                                client::IntoSink(PlySink(output)), {});
}

Result<RefineJobSummary> RefineLocally(const std::string& input, const std::string& output,
                                       const RefineOptions& options) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(input, ReadOptions{}));
  return RunRefineJob(*source, PlySink(output), options);
}

Result<client::RemoteRefineResult> RefineRemotely(const client::RemoteOptions& remote,
                                                  const std::string& input,
                                                  const std::string& output,
                                                  const RefineOptions& options) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(input, ReadOptions{}));
  return client::RemoteRefine(remote, client::ChunksOf(*source), options,
                              client::IntoSink(PlySink(output)), {});
}

}  // namespace pcm::testing
