// The server end to end over loopback: local and remote output identical, concurrent clients,
// health and reflection.
#include "server/server.h"

#include <future>
#include <thread>

#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include "client/remote.h"
#include "core/io/point_file.h"
#include "core/pipeline/refine_job.h"
#include "tests/server/server_fixture.h"

namespace pcm::testing {
namespace {

// `dense` simplified to 10 % in process, as <dir>/compact.ply; empty when that failed.
std::string CompactOf(const ScratchDir& dir, const std::string& dense) {
  const std::string compact = dir.File("compact.ply");
  const auto done = SimplifyLocally(dense, compact, {.rate = 0.1});
  EXPECT_TRUE(done.ok()) << done.status().ToString();
  return done.ok() ? compact : std::string();
}

struct Case {
  std::string name;
  std::string input;  // a file in the scratch dir or tests/data
  SimplifyOptions options;
};

void ExpectSameAsLocal(const client::RemoteOptions& remote, const ScratchDir& dir, const Case& c) {
  const std::string local = dir.File(c.name + "-local.ply");
  const std::string remote_out = dir.File(c.name + "-remote.ply");
  auto local_summary = SimplifyLocally(c.input, local, c.options);
  ASSERT_TRUE(local_summary.ok()) << c.name << ": " << local_summary.status().ToString();
  auto remote_result = SimplifyRemotely(remote, c.input, remote_out, c.options);
  ASSERT_TRUE(remote_result.ok()) << c.name << ": " << remote_result.status().ToString();
  const std::string local_bytes = ReadFileBytes(local);
  ASSERT_FALSE(local_bytes.empty());
  EXPECT_TRUE(local_bytes == ReadFileBytes(remote_out)) << c.name << ": outputs differ";
  const SimplifyStats& a = local_summary->stats;
  const SimplifyStats& b = remote_result->summary.stats;
  EXPECT_EQ(a.input_points, b.input_points) << c.name;
  EXPECT_EQ(a.output_points, b.output_points) << c.name;
  EXPECT_EQ(a.achieved_rate, b.achieved_rate) << c.name;
  EXPECT_EQ(a.leaves_by_class, b.leaves_by_class) << c.name;
  EXPECT_EQ(a.leaves_by_rule, b.leaves_by_rule) << c.name;
  EXPECT_EQ(a.special_acting_as, b.special_acting_as) << c.name;
  EXPECT_EQ(a.points_by_feature, b.points_by_feature) << c.name;
  EXPECT_EQ(local_summary->input_format, remote_result->summary.input_format) << c.name;
  EXPECT_GT(remote_result->transfer.bytes_sent, 12 * a.input_points) << c.name;
}

TEST(ServerTest, RemoteOutputIsByteIdenticalToLocal) {
  ScratchDir dir;
  TestServer server;
  const std::vector<Case> cases = {
      {"bunny", WriteSampledModel(dir, "bunny.off", 200'000, "bunny.ply"), {.rate = 0.1}},
      {"fandisk",
       WriteSampledModel(dir, "fandisk.off", 200'000, "fandisk.ply"),
       {.target_points = 7'000, .seed = 5}},
      {"building", DataPath("building.ply"), {.rate = 0.2}},  // ascii PLY
      {"kitten", DataPath("kitten.xyz"), {.rate = 0.3}},      // no declared point count
      // Georeferenced: the origin travels up in the cloud's header and down in the output's.
      {"georeferenced",
       WriteSampledModel(dir, "bunny.off", 50'000, "geo.ply", Vec3d(500'000, 4'500'000, 100)),
       {.rate = 0.1}},
  };
  for (const Case& c : cases) ExpectSameAsLocal(server.Remote(), dir, c);
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

TEST(ServerTest, NonDefaultOptionsTravel) {
  ScratchDir dir;
  TestServer server;
  SimplifyOptions options{.rate = 0.05, .seed = 9};
  options.octree.leaf_capacity = 30;
  options.classify.use_plane_fit = false;
  options.classify.flat_max_l0 = 0.08;
  options.classify.special_below = 10;
  ExpectSameAsLocal(server.Remote(), dir,
                    {"options", WriteSampledModel(dir, "fandisk.off", 100'000, "f.ply"), options});
}

TEST(ServerTest, EightConcurrentClientsGetTheirLocalResults) {
  ScratchDir dir;
  server::ServiceConfig config;
  config.max_jobs = 8;
  config.threads = 1;
  TestServer server(config);
  const std::string bunny = WriteSampledModel(dir, "bunny.off", 60'000, "bunny.ply");
  const std::string fandisk = WriteSampledModel(dir, "fandisk.off", 60'000, "fandisk.ply");
  std::vector<Case> cases;
  for (int i = 0; i < 8; ++i) {
    const std::string& input = i % 3 == 0 ? bunny : i % 3 == 1 ? fandisk : DataPath("kitten.xyz");
    cases.push_back({"client" + std::to_string(i),
                     input,
                     {.rate = 0.04 + 0.03 * i, .seed = static_cast<uint64_t>(i + 1)}});
  }
  std::vector<std::string> local(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    local[i] = dir.File(cases[i].name + "-local.ply");
    ASSERT_TRUE(SimplifyLocally(cases[i].input, local[i], cases[i].options).ok());
  }
  std::vector<std::future<Status>> runs;
  for (size_t i = 0; i < cases.size(); ++i) {
    runs.push_back(std::async(std::launch::async, [&, i]() -> Status {
      auto result = SimplifyRemotely(server.Remote(), cases[i].input,
                                     dir.File(cases[i].name + "-remote.ply"), cases[i].options);
      return result.ok() ? Status::Ok() : result.status();
    }));
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    const Status status = runs[i].get();
    ASSERT_TRUE(status.ok()) << cases[i].name << ": " << status.ToString();
    EXPECT_TRUE(ReadFileBytes(local[i]) == ReadFileBytes(dir.File(cases[i].name + "-remote.ply")))
        << cases[i].name;
  }
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

TEST(ServerTest, HealthServiceAnswersServing) {
  TestServer server;
  auto whole = client::CheckHealth(server.Remote(), "");
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  EXPECT_EQ(*whole, "SERVING");
  auto service = client::CheckHealth(server.Remote(), server::kServiceName);
  ASSERT_TRUE(service.ok()) << service.status().ToString();
  EXPECT_EQ(*service, "SERVING");
  auto unknown = client::CheckHealth(server.Remote(), "no.such.Service");
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
}

// Asks the reflection service to list services, with hand-encoded messages (the reflection
// protos are not installed as headers): ServerReflectionRequest{list_services: ""} is field 7.
std::string ListServicesByReflection(const std::string& address) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  grpc::CompletionQueue queue;
  auto call = stub.PrepareCall(
      &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &queue);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&](intptr_t id) {
    EXPECT_TRUE(queue.Next(&tag, &ok));
    EXPECT_EQ(reinterpret_cast<intptr_t>(tag), id);
    return ok;
  };
  call->StartCall(reinterpret_cast<void*>(1));
  if (!step(1)) return "";
  const char request[] = {0x3a, 0x00};
  grpc::Slice slice(request, sizeof request);
  grpc::ByteBuffer out(&slice, 1);
  call->Write(out, reinterpret_cast<void*>(2));
  step(2);
  grpc::ByteBuffer in;
  call->Read(&in, reinterpret_cast<void*>(3));
  std::string text;
  if (step(3)) {
    std::vector<grpc::Slice> slices;
    EXPECT_TRUE(in.Dump(&slices).ok());
    for (const grpc::Slice& s : slices)
      text.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  call->WritesDone(reinterpret_cast<void*>(4));
  step(4);
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step(5);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return text;
}

TEST(ServerTest, ReflectionListsTheService) {
  TestServer server;
  const std::string listed = ListServicesByReflection(server.address());
  EXPECT_NE(listed.find("pcm.v1.PointCloudService"), std::string::npos) << listed;
  EXPECT_NE(listed.find("grpc.health.v1.Health"), std::string::npos) << listed;
}

TEST(ServerTest, RemoteRefineIsByteIdenticalToLocal) {
  ScratchDir dir;
  TestServer server;
  const std::string dense = WriteSampledModel(dir, "fandisk.off", 100'000, "fandisk.ply");
  const std::string compact = CompactOf(dir, dense);
  ASSERT_FALSE(compact.empty());
  auto sink = [](const std::string& path) -> SinkFactory {
    return [path](const OutputHeader& header) {
      return OpenPlyWriter(
          path,
          PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
    };
  };
  RefineOptions by_factor, by_rate;  // rate needs the compact file's original_points comment
  by_factor.factor = 4.0;
  by_rate.rate = 0.5;
  for (const RefineOptions& options : {by_factor, by_rate}) {
    const std::string local = dir.File("local.ply"), remote = dir.File("remote.ply");
    auto local_source = OpenPointFile(compact);
    ASSERT_TRUE(local_source.ok());
    auto local_summary = RunRefineJob(**local_source, sink(local), options);
    ASSERT_TRUE(local_summary.ok()) << local_summary.status().ToString();
    auto remote_source = OpenPointFile(compact);
    ASSERT_TRUE(remote_source.ok());
    auto remote_result = client::RemoteRefine(server.Remote(), client::ChunksOf(**remote_source),
                                              options, client::IntoSink(sink(remote)), {});
    ASSERT_TRUE(remote_result.ok()) << remote_result.status().ToString();
    EXPECT_TRUE(ReadFileBytes(local) == ReadFileBytes(remote)) << "refined outputs differ";
    EXPECT_EQ(local_summary->stats.output_points, remote_result->summary.stats.output_points);
    EXPECT_EQ(local_summary->stats.rounds.size(), remote_result->summary.stats.rounds.size());
    EXPECT_EQ(local_summary->stats.added_by_feature, remote_result->summary.stats.added_by_feature);
    EXPECT_GT(remote_result->summary.stats.output_points, 20'000u);
  }
  // A cloud without normals cannot be refined: the core's FAILED_PRECONDITION comes through.
  auto positions_only = OpenPointFile(dense, ReadOptions{.read_normals = false});
  ASSERT_TRUE(positions_only.ok());
  auto refused = client::RemoteRefine(server.Remote(), client::ChunksOf(**positions_only),
                                      by_factor, client::IntoSink(sink(dir.File("never.ply"))), {});
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition)
      << refused.status().ToString();
  EXPECT_FALSE(std::filesystem::exists(dir.File("never.ply")));
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

// A factor whose product with the input has no 64-bit value (1e300; any product of 2^63 or
// more) was undefined behaviour, then a job with a target of 2^63: it is INVALID_ARGUMENT naming
// the field, before any output, as in process.
TEST(ServerTest, ARefineFactorBeyondTheMostACloudHoldsIsInvalidArgument) {
  ScratchDir dir;
  TestServer server;
  const std::string compact =
      CompactOf(dir, WriteSampledModel(dir, "fandisk.off", 20'000, "fandisk.ply"));
  ASSERT_FALSE(compact.empty());
  for (const double factor : {1e300, 0x1p63 / 2000, 1e12}) {
    RefineOptions options;
    options.factor = factor;
    auto source = OpenPointFile(compact);
    ASSERT_TRUE(source.ok());
    const std::string never = dir.File("never.ply");
    auto refused = client::RemoteRefine(
        server.Remote(), client::ChunksOf(**source), options,
        client::IntoSink([never](const OutputHeader& header) {
          return OpenPlyWriter(
              never,
              PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
        }),
        {});
    EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument)
        << factor << ": " << refused.status().ToString();
    EXPECT_NE(refused.status().message().find("factor"), std::string::npos)
        << refused.status().ToString();
    EXPECT_NE(refused.status().message().find("above the most a cloud may hold"), std::string::npos)
        << refused.status().ToString();
    EXPECT_FALSE(std::filesystem::exists(never));
  }
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

}  // namespace
}  // namespace pcm::testing
