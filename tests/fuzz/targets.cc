#include "tests/fuzz/targets.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include "core/codec/crc32c.h"
#include "core/io/mesh_file.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_file.h"
#include "core/pipeline/refine_job.h"

namespace pcm::fuzz {
namespace {

Result<std::string> WriteInput(Bytes input, const ScratchDir& scratch, std::string_view name) {
  const std::string path = (scratch.path() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(input.data()),
            static_cast<std::streamsize>(input.size()));
  out.close();
  if (!out) return InternalError("cannot write the input file " + path);
  return path;
}

// What every reader promises of a chunk it delivers: the attributes it announced, and finite
// positions; and of an error: a message.
void CheckChunk(const PointBatch& chunk, const CloudInfo& info) {
  Require(chunk.attributes() == info.attributes, "a chunk carries the attributes info() names");
  for (const Vec3f& p : chunk.positions()) {
    Require(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()),
            "a reader delivers finite coordinates");
  }
}

Status Drain(PointSource& source) {
  for (;;) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source.Next());
    if (chunk.empty()) return Status::Ok();
    CheckChunk(chunk, source.info());
  }
}

// The input with the CRC of every whole frame made right (docs/pcmz-format.md "Frames"), so that
// mutations reach the header's and the blocks' decoders instead of stopping at the checksum.
std::vector<uint8_t> WithFrameCrcs(Bytes input) {
  constexpr size_t kPreamble = 5;   // "PCMZ", the version
  constexpr size_t kFrameHead = 5;  // the kind, the length
  constexpr size_t kCrcBytes = 4;
  std::vector<uint8_t> bytes(input.begin(), input.end());
  uint64_t at = kPreamble;
  while (at + kFrameHead <= bytes.size()) {
    uint32_t length = 0;
    for (size_t i = 0; i < 4; ++i) length |= uint32_t{bytes[at + 1 + i]} << (8 * i);
    const uint64_t end = at + kFrameHead + length;
    if (end + kCrcBytes > bytes.size()) break;
    const uint32_t crc = Crc32c(std::span(bytes).subspan(at, kFrameHead + length));
    for (size_t i = 0; i < 4; ++i) bytes[end + i] = static_cast<uint8_t>(crc >> (8 * i));
    at = end + kCrcBytes;
  }
  return bytes;
}

}  // namespace

Status ReadPointFile(Bytes input, const ScratchDir& scratch, std::string_view extension) {
  PCM_ASSIGN_OR_RETURN(const std::string path,
                       WriteInput(input, scratch, "input" + std::string(extension)));
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSource> source, OpenPointFile(path));
  return Drain(*source);
}

Status DecodePcmz(Bytes input, const ScratchDir& scratch) {
  PCM_ASSIGN_OR_RETURN(const std::string path,
                       WriteInput(WithFrameCrcs(input), scratch, "input.pcmz"));
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzFileSource> source, OpenPcmzFile(path));
  (void)OriginalPointsIn(source->header().comments);
  return Drain(*source);
}

Status ReadMeshFile(Bytes input, const ScratchDir& scratch) {
  PCM_ASSIGN_OR_RETURN(const std::string path, WriteInput(input, scratch, "mesh.off"));
  PCM_ASSIGN_OR_RETURN(const TriangleMesh mesh, ReadMesh(path));
  Require(!mesh.faces.empty(), "a mesh read has faces");
  for (const auto& face : mesh.faces) {
    for (const uint32_t v : face) Require(v < mesh.vertices.size(), "face indices are in range");
  }
  return Status::Ok();
}

Status RefineCompactCloud(Bytes input, const ScratchDir& scratch) {
  PCM_ASSIGN_OR_RETURN(const std::string path, WriteInput(input, scratch, "input.ply"));
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSource> source, OpenPointFile(path));
  RefineOptions options;
  if (HeaderValue(source->info().comments, "original_points")) {
    options.rate = 1;
  } else {
    options.factor = 2;
  }
  EngineOptions engine;
  engine.work_dir = scratch.path();
  engine.max_output_points = kMaxRefineOutput;
  const std::string output = (scratch.path() / "output.ply").string();
  const SinkFactory sink = [&](const OutputHeader& header) {
    return OpenPlyWriter(
        output,
        PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
  };
  PCM_ASSIGN_OR_RETURN(const std::optional<uint64_t> target,
                       PlannedRefineTarget(options, source->info()));
  (void)target;
  PCM_ASSIGN_OR_RETURN(const RefineJobSummary summary,
                       RunRefineJob(*source, sink, options, JobContext{.threads = 1}, engine));
  Require(summary.stats.output_points <= kMaxRefineOutput, "a job writes no more than its limit");
  return Status::Ok();
}

void Require(bool holds, const char* promise) {
  if (holds) return;
  std::fprintf(stderr, "fuzz: broken promise: %s\n", promise);
  std::abort();
}

Status Checked(Status status) {
  Require(status.ok() || !status.message().empty(), "an error says what went wrong");
  return status;
}

Result<ScratchDir> MakeScratchDir() { return JobDirectory::Create(WorkDirParent({})); }

Status ReadPlyPoints(Bytes input, const ScratchDir& scratch) {
  return ReadPointFile(input, scratch, ".ply");
}
Status ReadXyzPoints(Bytes input, const ScratchDir& scratch) {
  return ReadPointFile(input, scratch, ".xyz");
}
Status ReadOffPoints(Bytes input, const ScratchDir& scratch) {
  return ReadPointFile(input, scratch, ".off");
}

std::span<const Target> FileTargets() {
  static constexpr Target kTargets[] = {
      {"ply", ReadPlyPoints}, {"xyz", ReadXyzPoints}, {"off", ReadOffPoints},
      {"pcmz", DecodePcmz},   {"mesh", ReadMeshFile}, {"refine", RefineCompactCloud},
  };
  return kTargets;
}

}  // namespace pcm::fuzz
