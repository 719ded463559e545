#include "tests/soak/good_jobs.h"

#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "client/output_flags.h"
#include "client/remote_upload.h"
#include "core/compare/compare_summary.h"
#include "core/io/mesh_file.h"
#include "core/io/point_file.h"
#include "core/sampling/surface_sampler.h"
#include "tests/support/test_support.h"

namespace pcm::soak {
namespace {

// `count` points of the mesh `data_dir/model`, written to `path` as binary PLY with normals.
Status WriteSample(const std::string& data_dir, const std::string& model, size_t count,
                   uint64_t seed, const std::string& path) {
  PCM_ASSIGN_OR_RETURN(TriangleMesh mesh, ReadMesh(data_dir + "/" + model));
  PCM_ASSIGN_OR_RETURN(SurfaceSampler sampler, SurfaceSampler::Create(mesh, seed));
  return WritePlyFile(path, sampler.Next(count).points);
}

ReadOptions ReadFor(GoodKind kind) {
  return ReadOptions{.read_normals = kind != GoodKind::kSimplify};  // simplify sends positions
}

RefineOptions RefineBy(std::optional<double> rate, std::optional<double> factor) {
  RefineOptions options;
  options.rate = rate;
  options.factor = factor;
  return options;
}

std::string Extension(const GoodJob& job) { return job.pcmz_output ? ".pcmz" : ".ply"; }

// The report as both sides print it, but for the timings (the JSON's "seconds", the text's time
// line), which are the server's.
std::string ReportWithoutTimings(nlohmann::json json, const std::string& text) {
  json.erase("seconds");
  const size_t time_line = text.find("\n  time ");
  return json.dump(2) + "\n" +
         text.substr(0, time_line == std::string::npos ? text.size() : time_line + 1);
}

Result<std::string> RunLocally(const GoodJob& job, const std::string& output) {
  if (job.kind == GoodKind::kCompare) {
    PCM_ASSIGN_OR_RETURN(PointBatch original, ReadPointFile(job.input));
    PCM_ASSIGN_OR_RETURN(PointBatch test, ReadPointFile(job.test));
    std::optional<TriangleMesh> mesh;
    if (!job.mesh.empty()) {
      PCM_ASSIGN_OR_RETURN(mesh, ReadMesh(job.mesh));
    }
    PCM_ASSIGN_OR_RETURN(CompareReport report,
                         Compare(original, test, mesh ? &*mesh : nullptr, {.mode = job.mode}));
    return ReportWithoutTimings(CompareJson(report), CompareText(report));
  }
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(job.input, ReadFor(job.kind)));
  const SinkFactory sink = client::SinkTo(output, client::OutputFlags{});
  if (job.kind == GoodKind::kSimplify) {
    PCM_RETURN_IF_ERROR(RunSimplifyJob(*source, sink, job.simplify).status());
  } else {
    PCM_RETURN_IF_ERROR(RunRefineJob(*source, sink, job.refine).status());
  }
  return testing::ReadFileBytes(output);
}

// The job's cloud as the remote client describes and sends it.
Status HoldCloud(GoodJob* job) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(job->input, ReadFor(job->kind)));
  PCM_ASSIGN_OR_RETURN(job->points, ReadRest(*source));
  job->cloud = client::CloudHeaderOf(*source, job->points.attributes());
  job->cloud.set_point_count(job->points.size());
  return Status::Ok();
}

// Runs `job` locally into `dir/<stem><extension>`, which later jobs may read, and keeps what it
// gave.
Result<GoodJob> Prepared(GoodJob job, const std::filesystem::path& dir, const std::string& stem) {
  PCM_ASSIGN_OR_RETURN(job.expected, RunLocally(job, (dir / (stem + Extension(job))).string()));
  if (job.kind != GoodKind::kCompare) PCM_RETURN_IF_ERROR(HoldCloud(&job));
  return job;
}

}  // namespace

Result<std::vector<GoodJob>> PrepareGoodJobs(const std::filesystem::path& dir,
                                             const std::string& data_dir, uint64_t seed) {
  const auto file = [&](const std::string& name) { return (dir / name).string(); };
  PCM_RETURN_IF_ERROR(WriteSample(data_dir, "fandisk.off", 30'000, seed, file("fandisk.ply")));
  PCM_RETURN_IF_ERROR(WriteSample(data_dir, "bunny.off", 20'000, seed, file("bunny.ply")));

  std::vector<GoodJob> jobs;
  const auto add = [&](GoodJob job, const std::string& stem) -> Status {
    PCM_ASSIGN_OR_RETURN(GoodJob prepared, Prepared(std::move(job), dir, stem));
    jobs.push_back(std::move(prepared));
    return Status::Ok();
  };
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kSimplify,
                           .name = "simplify fandisk 30000 --rate 0.1",
                           .input = file("fandisk.ply"),
                           .simplify = {.rate = 0.1}},
                          "fandisk-10"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kSimplify,
                           .name = "simplify fandisk 30000 --rate 0.05 --seed 5 to .pcmz",
                           .input = file("fandisk.ply"),
                           .simplify = {.rate = 0.05, .seed = 5},
                           .pcmz_output = true},
                          "fandisk-5"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kSimplify,
                           .name = "simplify bunny 20000 --target-points 1500",
                           .input = file("bunny.ply"),
                           .simplify = {.target_points = 1'500}},
                          "bunny-1500"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kRefine,
                           .name = "refine fandisk 3000 --rate 1",
                           .input = file("fandisk-10.ply"),
                           .refine = RefineBy(/*rate=*/1.0, /*factor=*/{})},
                          "fandisk-refined"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kRefine,
                           .name = "refine bunny 1500 --rate 1",
                           .input = file("bunny-1500.ply"),
                           .refine = RefineBy(/*rate=*/1.0, /*factor=*/{})},
                          "bunny-refined"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kRefine,
                           .name = "refine bunny 1500 --factor 4 to .pcmz",
                           .input = file("bunny-1500.ply"),
                           .refine = RefineBy(/*rate=*/{}, /*factor=*/4.0),
                           .pcmz_output = true},
                          "bunny-6000"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kCompare,
                           .name = "compare fandisk 30000 with its 10 %",
                           .input = file("fandisk.ply"),
                           .test = file("fandisk-10.ply")},
                          "fandisk-compare"));
  PCM_RETURN_IF_ERROR(add({.kind = GoodKind::kCompare,
                           .name = "compare bunny 20000 with its refined cloud --mesh",
                           .input = file("bunny.ply"),
                           .test = file("bunny-refined.ply"),
                           .mesh = data_dir + "/bunny.off"},
                          "bunny-compare"));
  return jobs;
}

Result<bool> RunRemotely(const GoodJob& job, const client::RemoteOptions& remote,
                         const std::string& output_stem) {
  if (job.kind == GoodKind::kCompare) {
    PCM_ASSIGN_OR_RETURN(auto original, OpenPointFile(job.input));
    PCM_ASSIGN_OR_RETURN(auto test, OpenPointFile(job.test));
    PCM_ASSIGN_OR_RETURN(client::RemoteCompareResult result,
                         client::RemoteCompare(remote, *original, *test, job.mesh, job.mode));
    nlohmann::json report = nlohmann::json::parse(result.report_json, nullptr, false);
    return !report.is_discarded() &&
           ReportWithoutTimings(std::move(report), result.report_text) == job.expected;
  }
  const std::string output = output_stem + Extension(job);
  client::RemoteOutput answer;
  if (job.pcmz_output) {
    answer.pcmz_file = output;
    answer.pcmz = client::PcmzCodingOf(client::OutputFlags{});
  } else {
    answer.open_sink = client::SinkTo(output, client::OutputFlags{});
  }
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(job.input, ReadFor(job.kind)));
  const client::RemoteInput sent = client::ChunksOf(*source);
  const Status status =
      job.kind == GoodKind::kSimplify
          ? client::RemoteSimplify(remote, sent, job.simplify, answer, {}).status()
          : client::RemoteRefine(remote, sent, job.refine, answer, {}).status();
  PCM_RETURN_IF_ERROR(status);
  const bool same = testing::ReadFileBytes(output) == job.expected;
  std::error_code ignored;
  std::filesystem::remove(output, ignored);
  return same;
}

}  // namespace pcm::soak
