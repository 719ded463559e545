// .pcmz on the wire: a Simplify or Refine answer coded by the server is the local .pcmz byte for
// byte; a cloud coded on the client (or a .pcmz file sent as it is) gives the output of a plain
// upload; a corrupted piece or another format version is INVALID_ARGUMENT naming what is wrong.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/codec/pcmz_stream.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_file.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

constexpr Attributes kOutputPlanes{.normals = true, .features = true};

// The sink `pcm simplify|refine OUT.pcmz` writes through (client/output_flags.cc SinkTo).
SinkFactory LocalPcmzSink(const std::string& path, const PcmzCoding& coding) {
  return [path, coding](const OutputHeader& header) -> Result<std::unique_ptr<PointSink>> {
    PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzFileWriter> writer,
                         OpenPcmzWriter(path, PcmzWriteOptionsFor(coding, kOutputPlanes,
                                                                  header.comments, header.origin)));
    return std::unique_ptr<PointSink>(std::move(writer));
  };
}

SinkFactory LocalPlySink(const std::string& path) {
  return [path](const OutputHeader& header) {
    return OpenPlyWriter(path, PlyWriteOptions{kOutputPlanes, header.comments, header.origin});
  };
}

client::RemoteOutput PcmzOutput(const std::string& path, const PcmzCoding& coding) {
  client::RemoteOutput output;
  output.pcmz_file = path;
  output.pcmz = coding;
  return output;
}

client::RemoteOutput PlyOutput(const std::string& path) {
  return client::IntoSink(LocalPlySink(path));
}

PcmzCoding Coding(std::optional<double> precision, double tolerance) {
  PcmzCoding coding;
  coding.precision = precision;
  coding.normal_tolerance_degrees = tolerance;
  return coding;
}

// Simplifies `input` in process to `output` coded as `coding`.
void SimplifyToPcmzLocally(const std::string& input, const std::string& output,
                           const SimplifyOptions& options, const PcmzCoding& coding) {
  auto source = OpenPointFile(input, ReadOptions{.read_normals = false});
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  auto done = RunSimplifyJob(**source, LocalPcmzSink(output, coding), options);
  ASSERT_TRUE(done.ok()) << done.status().ToString();
}

TEST(PcmzWireTest, EncodedRemoteSimplifyIsTheLocalPcmzByteForByte) {
  ScratchDir dir;
  TestServer server;
  const std::string fandisk = WriteSampledModel(dir, "fandisk.off", 200'000, "fandisk.ply");
  const std::string geo =
      WriteSampledModel(dir, "bunny.off", 50'000, "geo.ply", Vec3d(500'000, 4'500'000, 100));
  struct Case {
    std::string name, input;
    SimplifyOptions options;
    PcmzCoding coding;
  };
  const std::vector<Case> cases = {
      {"derived step", fandisk, {.rate = 0.1, .seed = 3}, Coding(std::nullopt, 5)},
      {"given step", fandisk, {.target_points = 9'000, .seed = 5}, Coding(1.0 / 4096, 2)},
      {"georeferenced", geo, {.rate = 0.2}, Coding(1.0 / 1024, 10)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string local = dir.File("local.pcmz"), remote = dir.File("remote.pcmz");
    SimplifyToPcmzLocally(c.input, local, c.options, c.coding);
    auto source = OpenPointFile(c.input, ReadOptions{.read_normals = false});
    ASSERT_TRUE(source.ok());
    client::RemoteInput input;
    input.source = source->get();
    auto result =
        client::RemoteSimplify(server.Remote(), input, c.options, PcmzOutput(remote, c.coding), {});
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const std::string local_bytes = ReadFileBytes(local);
    ASSERT_FALSE(local_bytes.empty());
    EXPECT_TRUE(local_bytes == ReadFileBytes(remote)) << "the .pcmz files differ";
    EXPECT_TRUE(result->transfer.pcmz_output);
    // Coded, the answer is the file and a few messages, far below 25 bytes a point as chunks.
    const uint64_t points = result->summary.stats.output_points;
    EXPECT_LT(result->transfer.bytes_received, local_bytes.size() + 16'384);
    EXPECT_LT(result->transfer.bytes_received, 25 * points / 3);
  }
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

// `points` as a .pcmz upload on a grid of `step` delivers them, written as PLY: on the grid, and in
// the codec's order within each block of 65,536 (as `pcm encode --precision STEP` then `pcm
// decode` give them).
std::string WriteAsCoded(const ScratchDir& dir, const std::string& file,
                         std::span<const Vec3f> points, double step) {
  PointBatch batch;
  for (const Vec3f& p : points) batch.Append(p);
  PcmzWriteOptions options;
  options.precision = step;
  const std::string coded = dir.File(file + ".pcmz");
  auto writer = OpenPcmzWriter(coded, options);
  EXPECT_TRUE(writer.ok());
  EXPECT_TRUE((*writer)->Write(batch).ok());
  EXPECT_TRUE((*writer)->Commit().ok());
  auto source = OpenPointFile(coded);
  EXPECT_TRUE(source.ok());
  const std::string path = dir.File(file);
  auto sink = OpenPlyWriter(path, PlyWriteOptions{});
  EXPECT_TRUE(sink.ok());
  while (true) {
    auto block = (*source)->Next();
    EXPECT_TRUE(block.ok());
    if (!block.ok() || block->empty()) break;
    EXPECT_TRUE((*sink)->Write(*block).ok());
  }
  EXPECT_TRUE((*sink)->Commit().ok());
  return path;
}

TEST(PcmzWireTest, AnEncodedUploadGivesTheOutputOfAPlainUpload) {
  ScratchDir dir;
  TestServer server;
  constexpr double kStep = 1.0 / 2048;
  const SampledModel model = SampleModel("fandisk.off", 150'000, 9);
  const std::string on_grid =
      WriteAsCoded(dir, "on-grid.ply", model.samples.points.positions(), kStep);
  const SimplifyOptions options{.rate = 0.1, .seed = 4};
  const std::string plain_out = dir.File("plain.ply"), coded_out = dir.File("coded.ply");

  auto plain = SimplifyRemotely(server.Remote(), on_grid, plain_out, options);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  auto source = OpenPointFile(on_grid, ReadOptions{.read_normals = false});
  ASSERT_TRUE(source.ok());
  client::RemoteInput input;
  input.source = source->get();
  input.upload_precision = kStep;
  auto coded = client::RemoteSimplify(server.Remote(), input, options, PlyOutput(coded_out), {});
  ASSERT_TRUE(coded.ok()) << coded.status().ToString();

  EXPECT_TRUE(ReadFileBytes(plain_out) == ReadFileBytes(coded_out)) << "the outputs differ";
  EXPECT_EQ(plain->summary.stats.input_points, coded->summary.stats.input_points);
  EXPECT_EQ(plain->summary.input_format, coded->summary.input_format);
  EXPECT_TRUE(coded->transfer.pcmz_upload);
  EXPECT_LT(coded->transfer.bytes_sent, plain->transfer.bytes_sent / 2)
      << "coded " << coded->transfer.bytes_sent << " bytes, plain " << plain->transfer.bytes_sent;

  client::RemoteInput bad = input;
  bad.upload_precision = -1;
  EXPECT_EQ(client::RemoteSimplify(server.Remote(), bad, options, PlyOutput(coded_out), {})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

TEST(PcmzWireTest, RefineOfAnEncodedInputIsTheLocalRefine) {
  ScratchDir dir;
  TestServer server;
  const std::string dense = WriteSampledModel(dir, "fandisk.off", 100'000, "fandisk.ply");
  const std::string compact = dir.File("compact.pcmz");
  SimplifyToPcmzLocally(dense, compact, {.rate = 0.1}, PcmzCoding{});
  RefineOptions options;
  options.rate = 0.5;  // from the "pcm original_points" comment the .pcmz header carries
  client::RemoteInput input;
  input.pcmz_file = compact;

  // To PLY, and coded as .pcmz by the server.
  const std::string local_ply = dir.File("local.ply"), remote_ply = dir.File("remote.ply");
  auto local_source = OpenPointFile(compact);
  ASSERT_TRUE(local_source.ok());
  auto local = RunRefineJob(**local_source, LocalPlySink(local_ply), options);
  ASSERT_TRUE(local.ok()) << local.status().ToString();
  auto remote = client::RemoteRefine(server.Remote(), input, options, PlyOutput(remote_ply), {});
  ASSERT_TRUE(remote.ok()) << remote.status().ToString();
  EXPECT_TRUE(ReadFileBytes(local_ply) == ReadFileBytes(remote_ply)) << "refined outputs differ";
  EXPECT_EQ(local->input_format, remote->summary.input_format);
  EXPECT_EQ(local->stats.output_points, remote->summary.stats.output_points);
  EXPECT_TRUE(remote->transfer.pcmz_upload);
  EXPECT_LT(remote->transfer.bytes_sent, ReadFileBytes(compact).size() + 4'096);

  const std::string local_pcmz = dir.File("local.pcmz"), remote_pcmz = dir.File("remote.pcmz");
  const PcmzCoding coding = Coding(1.0 / 4096, 3);
  local_source = OpenPointFile(compact);
  ASSERT_TRUE(local_source.ok());
  ASSERT_TRUE(RunRefineJob(**local_source, LocalPcmzSink(local_pcmz, coding), options).ok());
  auto coded =
      client::RemoteRefine(server.Remote(), input, options, PcmzOutput(remote_pcmz, coding), {});
  ASSERT_TRUE(coded.ok()) << coded.status().ToString();
  EXPECT_TRUE(ReadFileBytes(local_pcmz) == ReadFileBytes(remote_pcmz)) << "the .pcmz files differ";
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

// Runs `pcm ARGS...` (which hands --server to pcm-net); its exit code, its stdout in `out`.
int RunPcm(const std::vector<std::string>& args, std::string* out = nullptr) {
  std::string command = PCM_BINARY;
  for (const std::string& arg : args) command += " '" + arg + "'";
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  std::string text;
  char buffer[4096];
  while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  const int status = pclose(pipe);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PcmzWireTest, TheCliWritesTheServersPcmzAndSendsPcmzInput) {
  ScratchDir dir;
  TestServer server;
  const std::string input = WriteSampledModel(dir, "fandisk.off", 50'000, "fandisk.ply");
  const std::string local = dir.File("local.pcmz"), remote = dir.File("remote.pcmz");
  const std::vector<std::string> simplify = {"simplify", input,         "--rate",
                                             "0.1",      "--precision", "0.0009765625"};
  auto with = [](std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  std::string text;
  ASSERT_EQ(RunPcm(with(simplify, {local}), &text), 0) << text;
  ASSERT_EQ(RunPcm(with(simplify, {remote, "--server", server.address(), "--json"}), &text), 0)
      << text;
  EXPECT_TRUE(ReadFileBytes(local) == ReadFileBytes(remote)) << "the .pcmz files differ";
  EXPECT_NE(text.find("\"download\": \"pcmz\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"upload\": \"chunks\""), std::string::npos) << text;

  const std::string coded_up = dir.File("coded-up.ply");
  ASSERT_EQ(RunPcm({"simplify", input, coded_up, "--server", server.address(), "--upload-precision",
                    "0.0009765625", "--json"},
                   &text),
            0)
      << text;
  EXPECT_NE(text.find("\"upload\": \"pcmz\""), std::string::npos) << text;

  // A .pcmz input goes up as it is: refined, it is the local refinement.
  const std::string refined_local = dir.File("refined-local.ply");
  const std::string refined_remote = dir.File("refined-remote.ply");
  ASSERT_EQ(RunPcm({"refine", local, refined_local, "--factor", "3"}, &text), 0) << text;
  ASSERT_EQ(RunPcm({"refine", local, refined_remote, "--factor", "3", "--server", server.address(),
                    "--json"},
                   &text),
            0)
      << text;
  EXPECT_TRUE(ReadFileBytes(refined_local) == ReadFileBytes(refined_remote));
  EXPECT_NE(text.find("\"upload\": \"pcmz\""), std::string::npos) << text;
  EXPECT_NE(RunPcm({"simplify", local, dir.File("x.ply"), "--server", server.address(),
                    "--upload-precision", "0.001"},
                   &text),
            0);
  EXPECT_NE(text.find("is .pcmz already"), std::string::npos) << text;
}

// Raw streams: pieces as an encoder emits them, sent with a hand-made header.
class PcmzStreamTest : public ::testing::Test {
 protected:
  // A .pcmz stream of `count` fandisk points in blocks of 2,000, as the encoder's pieces.
  static std::vector<std::string> Pieces(size_t count) {
    const SampledModel model = SampleModel("fandisk.off", count, 11);
    PointBatch points;
    for (const Vec3f& p : model.samples.points.positions()) points.Append(p);
    codec::PcmzEncodeOptions options;
    options.block_points = 2'000;
    std::vector<std::string> pieces;
    codec::PcmzEncoder encoder(options, [&](std::vector<uint8_t> bytes) {
      pieces.emplace_back(bytes.begin(), bytes.end());
      return Status::Ok();
    });
    EXPECT_TRUE(encoder.Add(points).ok());
    EXPECT_TRUE(encoder.Finish().ok());
    return pieces;
  }

  // The pieces' bytes re-cut into messages of `size` bytes (any split is allowed).
  static std::vector<v1::JobRequest> Requests(const std::vector<std::string>& pieces,
                                              size_t size = 0) {
    std::vector<v1::JobRequest> requests;
    v1::JobRequest header = HeaderRequest(std::nullopt);
    header.mutable_header()->set_pcmz_input(true);
    requests.push_back(header);
    std::string all;
    for (const std::string& piece : pieces) all += piece;
    std::vector<std::string> cut = pieces;
    if (size > 0) {
      cut.clear();
      for (size_t at = 0; at < all.size(); at += size) cut.push_back(all.substr(at, size));
    }
    for (const std::string& piece : cut) {
      v1::JobRequest request;
      request.set_pcmz(piece);
      requests.push_back(request);
    }
    requests.push_back(EndRequest());
    return requests;
  }

  TestServer server_;
};

TEST_F(PcmzStreamTest, RawPiecesInAnySplitAreSimplified) {
  const std::vector<std::string> pieces = Pieces(10'000);
  ASSERT_EQ(pieces.size(), 7u);  // preamble and header, 5 blocks, end frame
  for (size_t size : {size_t{0}, size_t{777}}) {
    std::vector<v1::JobResponse> responses;
    const grpc::Status status = SendRaw(server_.address(), Requests(pieces, size), &responses);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_FALSE(responses.empty());
    ASSERT_TRUE(responses.back().has_simplify_summary());
    EXPECT_EQ(responses.back().simplify_summary().input_points(), 10'000u);
    EXPECT_EQ(responses.back().simplify_summary().input_format(), "test");
  }
}

TEST_F(PcmzStreamTest, ACorruptedBlockIsInvalidArgumentNamingTheBlock) {
  std::vector<std::string> pieces = Pieces(10'000);
  pieces[3][pieces[3].size() / 2] ^= 0x20;  // inside block 2's frame
  for (size_t size : {size_t{0}, size_t{777}}) {
    SCOPED_TRACE(size);
    const grpc::Status status = SendRaw(server_.address(), Requests(pieces, size));
    ExpectRefusal(status, grpc::StatusCode::INVALID_ARGUMENT, "block 2", server_);
    EXPECT_NE(status.error_message().find("CRC"), std::string::npos) << status.error_message();
  }
}

TEST_F(PcmzStreamTest, AnotherVersionIsInvalidArgument) {
  std::vector<std::string> pieces = Pieces(3'000);
  pieces[0][codec::kPreambleSize - 1] = 2;  // the version byte
  ExpectRefusal(SendRaw(server_.address(), Requests(pieces)), grpc::StatusCode::INVALID_ARGUMENT,
                "version 2", server_);

  std::vector<v1::JobRequest> chunks = {HeaderRequest(std::nullopt),
                                        ChunkRequest(std::vector<Vec3f>(100, Vec3f(1, 2, 3))),
                                        EndRequest()};
  for (uint32_t version : {0u, 2u}) {
    chunks[0].mutable_header()->mutable_pcmz_output()->set_format_version(version);
    ExpectRefusal(SendRaw(server_.address(), chunks), grpc::StatusCode::INVALID_ARGUMENT,
                  "pcmz_output.format_version " + std::to_string(version), server_);
  }
  chunks[0].mutable_header()->mutable_pcmz_output()->set_format_version(1);
  chunks[0].mutable_header()->mutable_pcmz_output()->set_normal_tolerance_degrees(90);
  ExpectRefusal(SendRaw(server_.address(), chunks), grpc::StatusCode::INVALID_ARGUMENT,
                "pcmz_output", server_);
}

TEST_F(PcmzStreamTest, ChunksAndPiecesDoNotMix) {
  const std::vector<std::string> pieces = Pieces(3'000);
  std::vector<v1::JobRequest> requests = Requests(pieces);
  requests.insert(requests.begin() + 2, ChunkRequest(std::vector<Vec3f>(10, Vec3f(1, 2, 3))));
  ExpectRefusal(SendRaw(server_.address(), requests), grpc::StatusCode::INVALID_ARGUMENT,
                "a point chunk after 1 .pcmz pieces", server_);

  requests = Requests(pieces);
  requests[0].mutable_header()->set_pcmz_input(false);
  ExpectRefusal(SendRaw(server_.address(), requests), grpc::StatusCode::INVALID_ARGUMENT,
                "did not set pcmz_input", server_);

  requests = Requests(pieces);
  requests.pop_back();  // no end marker
  ExpectRefusal(SendRaw(server_.address(), requests), grpc::StatusCode::INVALID_ARGUMENT,
                "without an end marker", server_);

  requests = Requests(pieces);
  requests.erase(requests.end() - 2);  // no end frame
  ExpectRefusal(SendRaw(server_.address(), requests), grpc::StatusCode::INVALID_ARGUMENT,
                "pcmz input", server_);
}

}  // namespace
}  // namespace pcm::testing
