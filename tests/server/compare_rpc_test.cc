// The Compare RPC over loopback: the remote report is the local one (but for its timings), with
// and without a mesh, and `pcm compare --server` prints what the local run prints; every
// malformed stream gets its code and message and leaves no files; the bearer token, --max-jobs,
// cancellation and deadlines work as for Simplify.
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "client/remote.h"
#include "core/compare/compare.h"
#include "core/compare/compare_summary.h"
#include "core/io/mesh_file.h"
#include "core/io/point_file.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

using grpc::StatusCode;

// The report without its timings: the JSON without "seconds", the text without its time line.
nlohmann::json WithoutSeconds(nlohmann::json report) {
  report.erase("seconds");
  return report;
}

std::string WithoutTimeLine(const std::string& text) {
  const size_t at = text.find("\n  time ");
  return at == std::string::npos ? text : text.substr(0, at + 1);
}

// fandisk sampled at 100,000 points (seed 7) and simplified to 10 % by the pipeline, as files.
class CompareRpcTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    original_ = WriteSampledModel(*dir_, "fandisk.off", 100'000, "fandisk.ply");
    compact_ = dir_->File("fandisk-10.ply");
    auto simplified = SimplifyLocally(original_, compact_, {.rate = 0.1, .seed = 3});
    ASSERT_TRUE(simplified.ok()) << simplified.status().ToString();
    std::printf("fandisk: 100000 points (sampling seed 7), simplified to %llu (seed 3)\n",
                static_cast<unsigned long long>(simplified->stats.output_points));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  // The local report, read as `pcm compare` reads the files.
  static CompareReport Local(const std::string& mesh_path, CompareMode mode) {
    auto original = ReadPointFile(original_);
    auto test = ReadPointFile(compact_);
    EXPECT_TRUE(original.ok() && test.ok());
    std::optional<TriangleMesh> mesh;
    if (!mesh_path.empty()) {
      auto read = ReadMesh(mesh_path);
      EXPECT_TRUE(read.ok()) << read.status().ToString();
      mesh = std::move(*read);
    }
    auto report = Compare(*original, *test, mesh ? &*mesh : nullptr, {.mode = mode});
    EXPECT_TRUE(report.ok()) << report.status().ToString();
    return std::move(report).value();
  }

  static Result<client::RemoteCompareResult> Remote(const client::RemoteOptions& remote,
                                                    const std::string& mesh_path,
                                                    CompareMode mode) {
    PCM_ASSIGN_OR_RETURN(auto original, OpenPointFile(original_));
    PCM_ASSIGN_OR_RETURN(auto test, OpenPointFile(compact_));
    return client::RemoteCompare(remote, *original, *test, mesh_path, mode);
  }

  static void ExpectSameReport(const CompareReport& local,
                               const client::RemoteCompareResult& remote) {
    const nlohmann::json local_json = CompareJson(local);
    const nlohmann::json remote_json = nlohmann::json::parse(remote.report_json);
    EXPECT_EQ(WithoutSeconds(remote_json), WithoutSeconds(local_json));
    // The bytes `pcm compare --json` prints, once the timings are the same.
    nlohmann::json retimed = remote_json;
    retimed["seconds"] = local_json["seconds"];
    EXPECT_EQ(retimed.dump(2), local_json.dump(2));
    EXPECT_EQ(WithoutTimeLine(remote.report_text), WithoutTimeLine(CompareText(local)));
    EXPECT_NE(remote.report_text.find("\n  time "), std::string::npos);
  }

  static ScratchDir* dir_;
  static std::string original_, compact_;
};

ScratchDir* CompareRpcTest::dir_ = nullptr;
std::string CompareRpcTest::original_;
std::string CompareRpcTest::compact_;

TEST_F(CompareRpcTest, RemoteReportIsTheLocalOne) {
  TestServer server;
  const CompareReport local = Local("", CompareMode::kAuto);
  ASSERT_EQ(local.mode, CompareMode::kCompact);
  auto remote = Remote(server.Remote(), "", CompareMode::kAuto);
  ASSERT_TRUE(remote.ok()) << remote.status().ToString();
  ExpectSameReport(local, *remote);
  const nlohmann::json j = nlohmann::json::parse(remote->report_json);
  EXPECT_EQ(j["mode"], "compact");
  EXPECT_EQ(j["original_points"], 100'000);
  EXPECT_EQ(j["test_points"], 10'000);
  EXPECT_EQ(j["distances"]["normalised"]["chamfer"].get<double>(),
            local.metrics.normalised.chamfer);
  EXPECT_EQ(j["psnr"]["d2"]["mse"].get<double>(), local.metrics.d2.mse);  // the original's normals
  EXPECT_FALSE(j.contains("mesh"));
  EXPECT_GT(remote->transfer.bytes_sent, 110'000u * 12);
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

TEST_F(CompareRpcTest, WithTheMeshTheMeshDistancesAreTheLocalOnes) {
  TestServer server;
  const std::string mesh = DataPath("fandisk.off");
  const CompareReport local = Local(mesh, CompareMode::kRefined);
  ASSERT_TRUE(local.mesh.has_value());
  auto remote = Remote(server.Remote(), mesh, CompareMode::kRefined);
  ASSERT_TRUE(remote.ok()) << remote.status().ToString();
  ExpectSameReport(local, *remote);
  const nlohmann::json j = nlohmann::json::parse(remote->report_json);
  EXPECT_EQ(j["mode"], "refined");
  ASSERT_TRUE(j.contains("mesh"));
  EXPECT_EQ(j["mesh"]["triangles"], local.mesh->triangles);
  EXPECT_EQ(j["mesh"]["normalised"]["mean"].get<double>(), local.mesh->normalised.mean);
  EXPECT_EQ(j["mesh"]["normalised"]["max"].get<double>(), local.mesh->normalised.max);
  EXPECT_NE(remote->report_text.find("to the mesh"), std::string::npos);
  EXPECT_EQ(server.WorkDirEntries(), 0u);

  // A file that is not a mesh is refused before the call.
  const std::string not_a_mesh = dir_->File("notes.txt");
  WriteFile(not_a_mesh, "no mesh here\n");
  auto refused = Remote(server.Remote(), not_a_mesh, CompareMode::kAuto);
  EXPECT_EQ(refused.status().code(), pcm::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("unknown mesh format"), std::string::npos)
      << refused.status().ToString();
}

// stdout of `pcm ARGS` and its exit code.
std::pair<std::string, int> Pcm(const std::string& args) {
  const std::string command = std::string(PCM_BINARY) + " " + args;
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

TEST_F(CompareRpcTest, PcmCompareWithServerPrintsWhatTheLocalRunPrints) {
  TestServer server;
  const std::string args =
      original_ + " " + compact_ + " --mesh " + DataPath("fandisk.off") + " --mode compact";
  const auto [local_text, local_code] = Pcm("compare " + args);
  const auto [remote_text, remote_code] = Pcm("compare " + args + " --server " + server.address());
  ASSERT_EQ(local_code, 0) << local_text;
  ASSERT_EQ(remote_code, 0) << remote_text;
  EXPECT_EQ(WithoutTimeLine(remote_text), WithoutTimeLine(local_text));
  EXPECT_EQ(remote_text.rfind("pcm compare: " + compact_ + " against " + original_ + "\n", 0), 0u)
      << remote_text;

  const auto [local_json, local_json_code] = Pcm("compare " + args + " --json");
  const auto [remote_json, remote_json_code] =
      Pcm("compare " + args + " --json --server " + server.address());
  ASSERT_EQ(remote_json_code, 0) << remote_json;
  ASSERT_FALSE(remote_json.empty());
  EXPECT_EQ(remote_json.back(), '\n');
  nlohmann::json remote = nlohmann::json::parse(remote_json);
  const nlohmann::json local = nlohmann::json::parse(local_json);
  EXPECT_EQ(WithoutSeconds(remote), WithoutSeconds(local));
  remote["seconds"] = local["seconds"];
  EXPECT_EQ(remote.dump(2) + "\n", local_json);  // the same bytes, but for the timings
  EXPECT_TRUE(server.WaitForWorkDirEntries(0, 1.0));
}

// Raw Compare streams, for crafted messages.
v1::CompareRequest Header(std::optional<uint64_t> original_count,
                          std::optional<uint64_t> test_count, const std::string& mesh_format = "",
                          std::optional<std::string> mode = std::nullopt) {
  v1::CompareRequest request;
  v1::CompareHeader* header = request.mutable_header();
  if (original_count) header->mutable_original()->set_point_count(*original_count);
  if (test_count) header->mutable_test()->set_point_count(*test_count);
  header->set_mesh_format(mesh_format);
  if (mode) header->set_mode(*mode);
  return request;
}

std::string Bytes(std::span<const Vec3f> positions) {
  return std::string(reinterpret_cast<const char*>(positions.data()), positions.size_bytes());
}

v1::CompareRequest OriginalChunk(std::span<const Vec3f> positions) {
  v1::CompareRequest request;
  request.mutable_original_chunk()->set_positions(Bytes(positions));
  return request;
}

v1::CompareRequest TestChunk(std::span<const Vec3f> positions) {
  v1::CompareRequest request;
  request.mutable_test_chunk()->set_positions(Bytes(positions));
  return request;
}

v1::CompareRequest MeshPiece(std::string bytes) {
  v1::CompareRequest request;
  request.set_mesh_chunk(std::move(bytes));
  return request;
}

v1::CompareRequest End() {
  v1::CompareRequest request;
  request.mutable_end();
  return request;
}

// Sends `requests` (stopping at the first failed write), half-closes, returns the call's status.
grpc::Status SendCompare(const std::string& address,
                         const std::vector<v1::CompareRequest>& requests,
                         v1::CompareResponse* response = nullptr,
                         const std::vector<std::pair<std::string, std::string>>& metadata = {}) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  for (const auto& [key, value] : metadata) context.AddMetadata(key, value);
  v1::CompareResponse ignored;
  auto stream = stub->Compare(&context, response ? response : &ignored);
  for (const v1::CompareRequest& request : requests) {
    if (!stream->Write(request)) break;
  }
  stream->WritesDone();
  return stream->Finish();
}

// A triangle whose face names vertex 7 of 3.
constexpr const char* kBadOff = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";

class MalformedCompareTest : public ::testing::Test {
 protected:
  static server::ServiceConfig Config() {
    server::ServiceConfig config;
    config.max_points_per_job = 50'000;
    config.max_jobs = 2;
    return config;
  }

  void SetUp() override {
    SampledModel model = SampleModel("fandisk.off", 4'000, 11);
    points_.assign(model.samples.points.positions().begin(),
                   model.samples.points.positions().end());
    for (size_t i = 0; i < points_.size(); i += 10) sparse_.push_back(points_[i]);
  }

  std::span<const Vec3f> Points(size_t begin, size_t end) const {
    return std::span<const Vec3f>(points_).subspan(begin, end - begin);
  }

  // Sends `requests`, expects `code` and a message containing `words`, and no work dir left.
  void Expect(const std::vector<v1::CompareRequest>& requests, StatusCode code,
              const std::string& words, size_t jobs_left_running = 0) {
    ExpectRefusal(SendCompare(server_.address(), requests), code, words, server_,
                  jobs_left_running);
  }

  void ExpectGoodCallSucceeds() {
    v1::CompareResponse response;
    const grpc::Status status =
        SendCompare(server_.address(),
                    {Header(4'000, sparse_.size()), OriginalChunk(Points(0, 2'000)),
                     OriginalChunk(Points(2'000, 4'000)), TestChunk(sparse_), End()},
                    &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    const nlohmann::json j = nlohmann::json::parse(response.report_json());
    EXPECT_EQ(j["mode"], "compact");
    EXPECT_EQ(j["original_points"], 4'000);
    EXPECT_EQ(j["test_points"], 400);
    EXPECT_NE(response.report_text().find("compact vs original"), std::string::npos);
    EXPECT_TRUE(server_.WaitForWorkDirEntries(0, 1.0));
  }

  TestServer server_{Config()};
  std::vector<Vec3f> points_, sparse_;
};

TEST_F(MalformedCompareTest, EachMalformedStreamGetsItsCodeAndMessage) {
  const auto all = Points(0, 4'000);
  v1::CompareRequest ragged = OriginalChunk(Points(0, 10));
  ragged.mutable_original_chunk()->mutable_positions()->resize(100);
  std::vector<Vec3f> nan_points(all.begin(), all.end());
  nan_points[1'234].y() = std::numeric_limits<float>::quiet_NaN();
  std::vector<Vec3f> far = sparse_;
  for (Vec3f& p : far) p.x() += 100.0f;
  std::vector<Vec3f> many(40'000, Vec3f(1, 2, 3));
  for (size_t i = 0; i < many.size(); ++i) many[i].x() = static_cast<float>(i);

  struct Malformed {
    const char* what;
    std::vector<v1::CompareRequest> requests;
    StatusCode code;
    std::string words;
  };
  const std::vector<Malformed> cases = {
      {"nothing at all", {}, StatusCode::INVALID_ARGUMENT, "closed before its header"},
      {"data before the header",
       {OriginalChunk(all), End()},
       StatusCode::INVALID_ARGUMENT,
       "data before the header: the first message is an original_chunk; it must be the header"},
      {"second header",
       {Header(4'000, 400), OriginalChunk(all), Header(4'000, 400)},
       StatusCode::INVALID_ARGUMENT,
       "a second header as message 3"},
      {"empty message",
       {Header(4'000, 400), v1::CompareRequest()},
       StatusCode::INVALID_ARGUMENT,
       "message 2 of the stream is empty"},
      {"bad mode",
       {Header(4'000, 400, "", "fast"), OriginalChunk(all), TestChunk(sparse_), End()},
       StatusCode::INVALID_ARGUMENT,
       "header: mode 'fast' is not a report mode: expected auto, compact or refined"},
      {"unknown mesh format",
       {Header(4'000, 400, "obj")},
       StatusCode::INVALID_ARGUMENT,
       "header: mesh_format 'obj' is not a mesh format: expected off or ply"},
      {"mesh piece without a mesh format",
       {Header(4'000, 400), MeshPiece("OFF\n")},
       StatusCode::INVALID_ARGUMENT,
       "a mesh_chunk, but the header's mesh_format is empty"},
      {"mesh piece after a point chunk",
       {Header(4'000, 400, "off"), MeshPiece(ReadFileBytes(DataPath("fandisk.off"))),
        OriginalChunk(all), MeshPiece("3 0 1 2\n")},
       StatusCode::INVALID_ARGUMENT,
       "a mesh_chunk after the point chunks began (message 4)"},
      {"bad mesh bytes",
       {Header(4'000, 400, "off"), MeshPiece(kBadOff), OriginalChunk(all), TestChunk(sparse_),
        End()},
       StatusCode::INVALID_ARGUMENT,
       "mesh.off:6: face 0: vertex index 7 out of range (allowed: 0 to 2)"},
      {"mesh format named, no mesh sent",
       {Header(4'000, 400, "ply"), OriginalChunk(all), TestChunk(sparse_), End()},
       StatusCode::INVALID_ARGUMENT,
       "mesh.ply: empty file"},
      {"mesh piece over 1 MiB",
       {Header(4'000, 400, "off"), MeshPiece(std::string((1 << 20) + 1, ' '))},
       StatusCode::INVALID_ARGUMENT,
       "mesh_chunk 0 has 1048577 bytes; a piece holds at most 1048576 (1 MiB)"},
      {"original chunk after a test chunk",
       {Header(std::nullopt, std::nullopt), OriginalChunk(Points(0, 2'000)), TestChunk(sparse_),
        OriginalChunk(Points(2'000, 4'000)), End()},
       StatusCode::INVALID_ARGUMENT,
       "an original_chunk after 1 test chunks: send every original chunk before the first test "
       "chunk"},
      {"test chunks without an original",
       {Header(std::nullopt, std::nullopt), TestChunk(sparse_), End()},
       StatusCode::INVALID_ARGUMENT,
       "original: no points before the first test chunk came"},
      {"bad stride",
       {Header(4'000, 400), ragged},
       StatusCode::INVALID_ARGUMENT,
       "original: chunk 0 (after 0 points): positions has 100 bytes, not a multiple of its "
       "12-byte stride"},
      {"NaN coordinate",
       {Header(4'000, 8'000), OriginalChunk(all), TestChunk(Points(0, 1'000)),
        TestChunk(nan_points)},
       StatusCode::INVALID_ARGUMENT,
       "test: chunk 1 (after 1000 points): point 2234 of the stream has a NaN coordinate y"},
      {"fewer original points than declared",
       {Header(4'000, 400), OriginalChunk(Points(0, 3'000)), TestChunk(sparse_), End()},
       StatusCode::INVALID_ARGUMENT,
       "original: the header declared 4000 points, the first test chunk came after 3000"},
      {"more test points than declared",
       {Header(4'000, 300), OriginalChunk(all), TestChunk(sparse_)},
       StatusCode::INVALID_ARGUMENT,
       "test: the header declared 300 points, chunk 0 brings the stream to 400"},
      {"fewer test points than declared",
       {Header(4'000, 500), OriginalChunk(all), TestChunk(sparse_), End()},
       StatusCode::INVALID_ARGUMENT,
       "test: the header declared 500 points, the end marker came after 400"},
      {"no end marker",
       {Header(std::nullopt, std::nullopt), OriginalChunk(all), TestChunk(sparse_)},
       StatusCode::INVALID_ARGUMENT,
       "closed after 3 messages (original 4000 points, test 400) without an end marker"},
      {"no test points",
       {Header(std::nullopt, std::nullopt), OriginalChunk(all), End()},
       StatusCode::INVALID_ARGUMENT,
       "test: no points before the end marker came"},
      {"nothing in common (core's refusal)",
       {Header(4'000, 400), OriginalChunk(all), TestChunk(far), End()},
       StatusCode::INVALID_ARGUMENT,
       "the clouds have nothing in common"},
      {"declared over the limit",
       {Header(1'000'000, 400)},
       StatusCode::RESOURCE_EXHAUSTED,
       "header: original.point_count 1000000 is over this server's limit of 50000 points a job "
       "(--max-points-per-job)"},
      {"declared over the limit together",
       {Header(30'000, 30'000)},
       StatusCode::RESOURCE_EXHAUSTED,
       "original.point_count 30000 and test.point_count 30000 make 60000 points, over this "
       "server's limit of 50000"},
      {"sent over the limit together",
       {Header(std::nullopt, std::nullopt), OriginalChunk(many), TestChunk(Points(0, 2'000)),
        TestChunk(many), End()},
       StatusCode::RESOURCE_EXHAUSTED,
       "test: chunk 1 brings the job to 82000 points, over this server's limit of 50000 "
       "(--max-points-per-job)"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    Expect(c.requests, c.code, c.words);
  }
  ExpectGoodCallSucceeds();
}

TEST_F(MalformedCompareTest, TheMeshGoesToTheJobsWorkDirWhichGoesWhenTheClientCancels) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  v1::CompareResponse response;
  auto stream = stub->Compare(&context, &response);
  ASSERT_TRUE(stream->Write(Header(4'000, 400, "off")));
  ASSERT_TRUE(stream->Write(MeshPiece("OFF\n3 1 0\n")));
  ASSERT_TRUE(server_.WaitForWorkDirEntries(1, 5.0)) << "the job never made its work dir";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::filesystem::path mesh_file;
  while (mesh_file.empty() && std::chrono::steady_clock::now() < deadline) {
    for (const auto& job : std::filesystem::directory_iterator(server_.work_dir())) {
      std::error_code error;
      const uint64_t size = std::filesystem::file_size(job.path() / "mesh.off", error);
      if (!error && size == 10) mesh_file = job.path() / "mesh.off";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(mesh_file.empty()) << "the mesh's piece is not in the job's work dir";
  EXPECT_EQ(server_.server().running_jobs(), 1);
  context.TryCancel();
  EXPECT_TRUE(server_.WaitForWorkDirEntries(0, 1.0)) << "work dir still there after 1 s";
  EXPECT_EQ(stream->Finish().error_code(), StatusCode::CANCELLED);
  ExpectGoodCallSucceeds();
}

TEST_F(MalformedCompareTest, DeadlineStopsTheJob) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  v1::CompareResponse response;
  auto stream = stub->Compare(&context, &response);
  ASSERT_TRUE(stream->Write(Header(4'000, 400)));
  ASSERT_TRUE(stream->Write(OriginalChunk(Points(0, 1'000))));
  EXPECT_EQ(stream->Finish().error_code(), StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(server_.WaitForWorkDirEntries(0, 1.0));
  ExpectGoodCallSucceeds();
}

TEST_F(MalformedCompareTest, CallsOverMaxJobsAreRefused) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<v1::CompareResponse> responses(2);
  std::vector<std::unique_ptr<grpc::ClientWriter<v1::CompareRequest>>> open;
  for (int i = 0; i < 2; ++i) {  // --max-jobs 2, both held open after the header
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    open.push_back(stub->Compare(contexts.back().get(), &responses[i]));
    ASSERT_TRUE(open.back()->Write(Header(4'000, 400)));
  }
  ASSERT_TRUE(server_.WaitForWorkDirEntries(2, 5.0));
  Expect({Header(4'000, 400), OriginalChunk(Points(0, 4'000)), TestChunk(sparse_), End()},
         StatusCode::RESOURCE_EXHAUSTED, "runs 2 jobs already, its limit (--max-jobs 2)",
         /*jobs_left_running=*/2);
  for (auto& stream : open) {  // the held calls complete normally
    ASSERT_TRUE(stream->Write(OriginalChunk(Points(0, 4'000))));
    ASSERT_TRUE(stream->Write(TestChunk(sparse_)));
    ASSERT_TRUE(stream->Write(End()));
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
  }
  for (const v1::CompareResponse& response : responses) {
    EXPECT_NE(response.report_text().find("compact vs original"), std::string::npos);
  }
  ExpectGoodCallSucceeds();
}

// A comparison runs in memory: clouds declared too large for the job's share of the server's
// memory are refused at the header, before their room is reserved.
TEST(CompareMemoryTest, DeclaredCloudsBeyondTheJobsMemoryAreRefusedAtTheHeader) {
  server::ServiceConfig config;
  config.memory_limit = uint64_t{1} << 30;
  config.max_jobs = 2;  // 512 MiB a job: about 6.8 M points of comparison
  TestServer server(config);
  ExpectRefusal(SendCompare(server.address(), {Header(100'000'000, 100'000'000)}),
                StatusCode::RESOURCE_EXHAUSTED,
                "header: comparing 100000000 with 100000000 points in memory needs about", server);
  SampledModel model = SampleModel("bunny.off", 2'000, 5);
  const std::span<const Vec3f> points = model.samples.points.positions();
  const grpc::Status fits = SendCompare(
      server.address(),
      {Header(2'000, 200), OriginalChunk(points), TestChunk(points.subspan(0, 200)), End()});
  EXPECT_TRUE(fits.ok()) << fits.error_message();
}

TEST(CompareTokenTest, AWrongTokenIsUnauthenticatedBeforeAnythingIsRead) {
  ScratchDir dir;
  WriteFile(dir.File("token"), "s3cret-token\n");
  server::ServiceConfig config;
  config.auth_token_file = dir.File("token");
  TestServer server(config);
  SampledModel model = SampleModel("bunny.off", 2'000, 5);
  const std::span<const Vec3f> points = model.samples.points.positions();
  const std::vector<v1::CompareRequest> requests = {Header(2'000, 200), OriginalChunk(points),
                                                    TestChunk(points.subspan(0, 200)), End()};
  for (const char* metadata : {"", "Bearer wrong-token", "s3cret-token"}) {
    SCOPED_TRACE(metadata);
    std::vector<std::pair<std::string, std::string>> headers;
    if (*metadata != '\0') headers.push_back({"authorization", metadata});
    const grpc::Status status = SendCompare(server.address(), requests, nullptr, headers);
    EXPECT_EQ(status.error_code(), StatusCode::UNAUTHENTICATED) << status.error_message();
    EXPECT_NE(status.error_message().find("token"), std::string::npos);
    EXPECT_EQ(server.WorkDirEntries(), 0u);
  }
  v1::CompareResponse response;
  const grpc::Status served = SendCompare(server.address(), requests, &response,
                                          {{"authorization", "Bearer s3cret-token"}});
  EXPECT_TRUE(served.ok()) << served.error_message();
  EXPECT_FALSE(response.report_json().empty());

  // The client's RemoteCompare, without the token.
  const std::string cloud = dir.File("bunny.ply");
  ASSERT_TRUE(WritePlyFile(cloud, model.samples.points).ok());
  auto original_source = OpenPointFile(cloud);
  auto test_source = OpenPointFile(cloud);
  ASSERT_TRUE(original_source.ok() && test_source.ok());
  auto refused = client::RemoteCompare(server.Remote(), **original_source, **test_source, "",
                                       CompareMode::kAuto);
  EXPECT_NE(refused.status().message().find("UNAUTHENTICATED"), std::string::npos)
      << refused.status().ToString();
  EXPECT_TRUE(server.WaitForWorkDirEntries(0, 1.0));
}

}  // namespace
}  // namespace pcm::testing
