// Every malformed stream gets its status code and a message a person can act on; the server
// keeps serving, leaves no files, and a good job succeeds afterwards. Also: cancellation,
// deadlines and --max-jobs.
#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "server/job_support.h"
#include "server/stream_source.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

using grpc::StatusCode;

class MalformedStreamTest : public ::testing::Test {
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
  }

  std::span<const Vec3f> Points(size_t begin, size_t end) const {
    return std::span<const Vec3f>(points_).subspan(begin, end - begin);
  }

  // Sends `requests`, expects `code` and a message containing `words`.
  void Expect(const std::vector<v1::JobRequest>& requests, StatusCode code,
              const std::string& words, size_t jobs_left_running = 0) {
    ExpectRefusal(SendRaw(server_.address(), requests), code, words, server_, jobs_left_running);
  }

  void ExpectGoodJobSucceeds() {
    std::vector<v1::JobResponse> responses;
    const grpc::Status status = SendRaw(server_.address(),
                                        {HeaderRequest(4'000), ChunkRequest(Points(0, 2'000)),
                                         ChunkRequest(Points(2'000, 4'000)), EndRequest()},
                                        &responses);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_FALSE(responses.empty());
    ASSERT_TRUE(responses.back().has_simplify_summary());
    EXPECT_EQ(responses.back().simplify_summary().output_points(), 400u);
  }

  TestServer server_{Config()};
  std::vector<Vec3f> points_;
};

TEST_F(MalformedStreamTest, EachMalformedStreamGetsItsCodeAndMessage) {
  const auto all = Points(0, 4'000);
  v1::JobRequest bad_rate = HeaderRequest(4'000, 0.0);
  v1::JobRequest refine_options = HeaderRequest(4'000);
  refine_options.mutable_header()->mutable_refine()->set_factor(4);
  v1::JobRequest ragged = ChunkRequest(Points(0, 10));
  ragged.mutable_chunk()->mutable_positions()->resize(100);
  v1::JobRequest undeclared_normals = ChunkRequest(all);
  undeclared_normals.mutable_chunk()->set_normals(std::string(4'000 * 12, '\0'));
  std::vector<Vec3f> nan_points(all.begin(), all.end());
  nan_points[1'234].y() = std::numeric_limits<float>::quiet_NaN();
  std::vector<Vec3f> inf_points(all.begin(), all.end());
  inf_points[17].z() = std::numeric_limits<float>::infinity();
  std::vector<Vec3f> many(60'000, Vec3f(1, 2, 3));
  for (size_t i = 0; i < many.size(); ++i) many[i].x() = static_cast<float>(i);

  struct Malformed {
    const char* what;
    std::vector<v1::JobRequest> requests;
    StatusCode code;
    std::string words;
  };
  const std::vector<Malformed> cases = {
      {"data before the header",
       {ChunkRequest(all), EndRequest()},
       StatusCode::INVALID_ARGUMENT,
       "data before the header: the first message is a point chunk"},
      {"nothing at all", {}, StatusCode::INVALID_ARGUMENT, "closed before its header"},
      {"bad options",
       {bad_rate, ChunkRequest(all), EndRequest()},
       StatusCode::INVALID_ARGUMENT,
       "rate"},
      {"refine options to Simplify",
       {refine_options},
       StatusCode::INVALID_ARGUMENT,
       "refine options sent to Simplify"},
      {"chunk not a multiple of the stride",
       {HeaderRequest(4'000), ragged},
       StatusCode::INVALID_ARGUMENT,
       "chunk 0 (after 0 points): positions has 100 bytes, not a "
       "multiple of its 12-byte stride"},
      {"undeclared plane",
       {HeaderRequest(4'000), undeclared_normals},
       StatusCode::INVALID_ARGUMENT,
       "do not declare normals"},
      {"NaN coordinate",
       {HeaderRequest(4'000), ChunkRequest(Points(0, 1'000)), ChunkRequest(nan_points)},
       StatusCode::INVALID_ARGUMENT,
       "chunk 1 (after 1000 points): point 2234 of the stream has "
       "a NaN coordinate y"},
      {"infinite coordinate",
       {HeaderRequest(4'000), ChunkRequest(inf_points)},
       StatusCode::INVALID_ARGUMENT,
       "point 17 of the stream has an infinite coordinate z"},
      {"fewer points than declared",
       {HeaderRequest(4'000), ChunkRequest(Points(0, 3'000)), EndRequest()},
       StatusCode::INVALID_ARGUMENT,
       "the header declared 4000 points, the stream ended after 3000"},
      {"more points than declared",
       {HeaderRequest(3'000), ChunkRequest(Points(0, 2'000)), ChunkRequest(Points(2'000, 4'000))},
       StatusCode::INVALID_ARGUMENT,
       "the header declared 3000 points, chunk 1 brings the stream "
       "to 4000"},
      {"no end marker",
       {HeaderRequest(std::nullopt), ChunkRequest(all)},
       StatusCode::INVALID_ARGUMENT,
       "closed after 1 chunks (4000 points) without an end marker"},
      {"second header",
       {HeaderRequest(4'000), ChunkRequest(all), HeaderRequest(4'000)},
       StatusCode::INVALID_ARGUMENT,
       "a second header after 1 chunks"},
      {"no points",
       {HeaderRequest(std::nullopt), EndRequest()},
       StatusCode::INVALID_ARGUMENT,
       "holds no points"},
      {"declared zero points",
       {HeaderRequest(0), EndRequest()},
       StatusCode::INVALID_ARGUMENT,
       "point_count is 0"},
      {"declared over the limit",
       {HeaderRequest(1'000'000)},
       StatusCode::RESOURCE_EXHAUSTED,
       "point_count 1000000 is over this server's limit of 50000 points a job "
       "(--max-points-per-job)"},
      {"sent over the limit",
       {HeaderRequest(std::nullopt), ChunkRequest(many), EndRequest()},
       StatusCode::RESOURCE_EXHAUSTED,
       "chunk 0 brings the job to 60000 points, over this "
       "server's limit of 50000"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    Expect(c.requests, c.code, c.words);
  }
  ExpectGoodJobSucceeds();
}

TEST_F(MalformedStreamTest, ClientDisconnectMidUploadCancelsTheJobAndRemovesItsWorkDir) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  auto context = std::make_unique<grpc::ClientContext>();
  auto stream = stub->Simplify(context.get());
  ASSERT_TRUE(stream->Write(HeaderRequest(4'000)));
  ASSERT_TRUE(stream->Write(ChunkRequest(Points(0, 1'000))));
  ASSERT_TRUE(server_.WaitForWorkDirEntries(1, 5.0)) << "the job never made its work dir";
  EXPECT_EQ(server_.server().running_jobs(), 1);
  const auto cancelled_at = std::chrono::steady_clock::now();
  context->TryCancel();
  EXPECT_TRUE(server_.WaitForWorkDirEntries(0, 1.0)) << "work dir still there after 1 s";
  while (server_.server().running_jobs() != 0 &&
         std::chrono::steady_clock::now() - cancelled_at < std::chrono::seconds(1)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server_.server().running_jobs(), 0);
  EXPECT_EQ(stream->Finish().error_code(), StatusCode::CANCELLED);
  ExpectGoodJobSucceeds();
}

TEST_F(MalformedStreamTest, DeadlineStopsTheJob) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  auto stream = stub->Simplify(&context);
  ASSERT_TRUE(stream->Write(HeaderRequest(4'000)));
  ASSERT_TRUE(stream->Write(ChunkRequest(Points(0, 1'000))));
  v1::JobResponse response;
  while (stream->Read(&response)) {
  }
  EXPECT_EQ(stream->Finish().error_code(), StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(server_.WaitForWorkDirEntries(0, 1.0));
  ExpectGoodJobSucceeds();
}

// A client's deadline fires a network latency before the server's copy of it (which started when
// the header arrived), and its cancel reached the server first: that was logged as CANCELLED, "the
// client went away", in 3 runs of 4.
TEST(StoppedStatusTest, ACallEndedJustBeforeItsDeadlineIsTheDeadline) {
  using std::chrono::milliseconds;
  const auto now = std::chrono::system_clock::now();
  EXPECT_EQ(server::StoppedStatus(false, now - milliseconds(5), now).code(),
            pcm::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(server::StoppedStatus(false, now + milliseconds(20), now).code(),
            pcm::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(server::StoppedStatus(false, now + std::chrono::seconds(30), now).code(),
            pcm::StatusCode::kCancelled);
  EXPECT_EQ(server::StoppedStatus(false, std::chrono::system_clock::time_point::max(), now).code(),
            pcm::StatusCode::kCancelled);  // no deadline
  EXPECT_EQ(server::StoppedStatus(true, now - milliseconds(5), now).code(),
            pcm::StatusCode::kUnavailable);
}

// A client that sent its header and then nothing held its --max-jobs slot for ever; now the
// job ends after --idle-timeout and the slot serves the next client.
TEST(IdleClientTest, AStalledClientFreesItsSlotAfterTheIdleTimeout) {
  server::ServiceConfig config;
  config.max_jobs = 1;
  config.idle_timeout_seconds = 0.5;
  TestServer server(config);
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext stalled;
  stalled.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  auto stream = stub->Simplify(&stalled);
  ASSERT_TRUE(stream->Write(HeaderRequest(4'000)));
  const auto start = std::chrono::steady_clock::now();
  v1::JobResponse response;
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(status.error_code(), StatusCode::DEADLINE_EXCEEDED);
  EXPECT_NE(status.error_message().find("no message from the client for 0.5 s (--idle-timeout)"),
            std::string::npos)
      << status.error_message();
  EXPECT_LT(waited, 10.0);  // the client's own deadline is 20 s away
  EXPECT_TRUE(server.WaitForWorkDirEntries(0, 1.0));
  // The one slot is free again: a good job runs.
  ExpectGoodSimplify(server);
}

TEST_F(MalformedStreamTest, JobsOverMaxJobsAreRefusedUntilOneEnds) {
  auto channel = grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>>> open;
  for (int i = 0; i < 2; ++i) {  // --max-jobs 2, both held open mid-upload
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    open.push_back(stub->Simplify(contexts.back().get()));
    ASSERT_TRUE(open.back()->Write(HeaderRequest(4'000)));
  }
  ASSERT_TRUE(server_.WaitForWorkDirEntries(2, 5.0));
  Expect({HeaderRequest(4'000), ChunkRequest(Points(0, 4'000)), EndRequest()},
         StatusCode::RESOURCE_EXHAUSTED, "runs 2 jobs already, its limit (--max-jobs 2)",
         /*jobs_left_running=*/2);
  ASSERT_EQ(server_.WorkDirEntries(), 2u);
  // The held jobs complete normally.
  for (auto& stream : open) {
    ASSERT_TRUE(stream->Write(ChunkRequest(Points(0, 4'000))));
    ASSERT_TRUE(stream->Write(EndRequest()));
    stream->WritesDone();
    v1::JobResponse response;
    while (stream->Read(&response)) {
    }
    EXPECT_TRUE(stream->Finish().ok());
  }
  ExpectGoodJobSucceeds();
}

// The source alone: chunks are pulled one Read() at a time, only when Next() is called.
class ScriptedReader final : public server::RequestReader {
 public:
  explicit ScriptedReader(std::vector<v1::JobRequest> script) : script_(std::move(script)) {}
  Result<bool> Read(v1::JobRequest* request) override {
    ++reads_;
    if (next_ == script_.size()) return false;
    *request = script_[next_++];
    return true;
  }
  int reads() const { return reads_; }

 private:
  std::vector<v1::JobRequest> script_;
  size_t next_ = 0;
  int reads_ = 0;
};

TEST_F(MalformedStreamTest, RefineOutputsBeyondTheLimitAreRefusedBeforeTheJobRuns) {
  // --max-points-per-job 50,000 bounds what a job writes too: 2,000 points refined 500 times
  // would be 1,000,000. Refused before a point is read (the file declares its count).
  ScratchDir dir;
  const std::string input = WriteSampledModel(dir, "fandisk.off", 2'000, "small.ply");
  RefineOptions options;
  options.factor = 500;
  auto refused = RefineRemotely(server_.Remote(), input, dir.File("big.ply"), options);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), pcm::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("the output of 1000000 points is beyond the limit of "
                                            "50000 points a job (--max-output-points-per-job)"),
            std::string::npos)
      << refused.status().message();
  EXPECT_FALSE(std::filesystem::exists(dir.File("big.ply")));
  options.factor = 20;  // 40,000 points: within the limit
  auto done = RefineRemotely(server_.Remote(), input, dir.File("fine.ply"), options);
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  EXPECT_EQ(server_.WorkDirEntries(), 0u);
}

TEST_F(MalformedStreamTest, StreamSourcePullsOneMessagePerChunk) {
  ScriptedReader reader({ChunkRequest(Points(0, 100)), ChunkRequest({}),
                         ChunkRequest(Points(100, 300)), EndRequest()});
  server::StreamSource source(reader, {.info = {}, .declared = {}, .declared_count = 300});
  EXPECT_EQ(reader.reads(), 0);
  auto first = source.Next();
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->size(), 100u);
  EXPECT_EQ(reader.reads(), 1);
  auto second = source.Next();  // skips the empty chunk
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->size(), 200u);
  EXPECT_EQ(second->positions()[0], points_[100]);
  EXPECT_EQ(reader.reads(), 3);
  auto end = source.Next();
  ASSERT_TRUE(end.ok());
  EXPECT_TRUE(end->empty());
  EXPECT_TRUE(source.Next()->empty());
  EXPECT_EQ(reader.reads(), 4);
}

}  // namespace
}  // namespace pcm::testing
