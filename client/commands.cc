#include "client/commands.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "client/cloud_commands.h"
#include "client/codec_commands.h"
#include "client/engine_flags.h"
#include "client/flag_checks.h"
#include "client/local_job.h"
#include "client/output_flags.h"
#include "client/progress_bar.h"
#include "client/space_check.h"
#ifdef PCM_NETWORK
#include "client/remote_commands.h"
#endif
#include "client/summary.h"
#include "core/geometry/box.h"
#include "core/io/mesh_file.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_file.h"
#include "core/pipeline/engine.h"
#include "core/pipeline/simplify_job.h"
#include "core/sampling/surface_sampler.h"

namespace pcm::client {

struct Commands::SimplifyArgs {
  std::string input, output;
  SimplifyOptions options;
  uint64_t target_points = 0;
  bool no_plane_fit = false;
  int threads = 0;
  bool json = false;
  bool report = false;       // --report: compare the compact cloud with its input afterwards
  EngineFlags engine;        // --memory-limit, --work-dir: for a run in process only
  OutputFlags output_flags;  // --format, --precision, --normal-tolerance
#ifdef PCM_NETWORK
  RemoteFlags remote;  // --server ADDR: run on a pcm server instead of in process
#endif
};

struct Commands::SampleArgs {
  std::string mesh, output;
  uint64_t points = 0;
  uint64_t seed = 1;
};

struct Commands::InfoArgs {
  std::string file;
  bool json = false;
};

namespace {

int Fail(const Status& status) {
  spdlog::error("{}", status.ToString());
  return 1;
}

void AddSimplifyFlags(CLI::App& cmd, auto& a) {
  cmd.add_option("input", a.input, "Dense cloud: PLY, XYZ or OFF")->required();
  cmd.add_option("output", a.output, "Compact cloud to write (binary PLY, or .pcmz)")
      ->required()
      ->check(NonEmptyPath());
  auto* rate =
      cmd.add_option("--rate", a.options.rate, "Compaction rate in (0, 1]: output / input points")
          ->capture_default_str();
  AddCountOption(cmd, "--target-points", a.target_points,
                 "Number of output points (instead of --rate)")
      ->excludes(rate);
  AddWholeOption(cmd, "--seed", a.options.seed, "Seed of every random choice (default 1)", 0,
                 std::numeric_limits<uint64_t>::max());
  cmd.add_option("--leaf-capacity", a.options.octree.leaf_capacity,
                 "Subdivide octree nodes holding more points than this")
      ->capture_default_str();
  ClassifyOptions& c = a.options.classify;
  cmd.add_option("--flat-max-l0", c.flat_max_l0, "Table 6: flat if λ0 ≤ this")
      ->capture_default_str();
  cmd.add_option("--crease-min-l2", c.crease_min_l2, "Table 6: crease if λ2 ≥ this ...")
      ->capture_default_str();
  cmd.add_option("--crease-min-ratio", c.crease_min_ratio, "... and λ0/λ1 ≥ this")
      ->capture_default_str();
  cmd.add_option("--corner-min-l0", c.corner_min_l0, "Table 6: corner if λ0 ≥ this")
      ->capture_default_str();
  cmd.add_option("--special-below", c.special_below,
                 "Leaves with fewer points are special (resolved by neighbours)")
      ->capture_default_str();
  cmd.add_option("--plane-tolerance", c.plane_tolerance,
                 "Plane-fit inlier distance, as a share of a leaf's diagonal")
      ->capture_default_str();
  cmd.add_flag("--no-plane-fit", a.no_plane_fit, "Classify by Table 6 thresholds alone");
  AddThreadsOption(cmd, a.threads, "Worker threads (0 = all cores)");
  cmd.add_flag("--json", a.json, "Print the summary as JSON on stdout");
  cmd.add_flag("--report", a.report,
               "Then compare the compact cloud with the input (as pcm compare does)");
  AddEngineFlags(cmd, a.engine);
  AddOutputFlags(cmd, a.output_flags);
}

}  // namespace

Commands::Commands(CLI::App& app)
    : simplify_args_(std::make_shared<SimplifyArgs>()),
      sample_args_(std::make_shared<SampleArgs>()),
      info_args_(std::make_shared<InfoArgs>()) {
  simplify_ = app.add_subcommand("simplify", "Make a dense cloud compact, keeping its features");
  AddSimplifyFlags(*simplify_, *simplify_args_);
#ifdef PCM_NETWORK
  AddRemoteFlags(*simplify_, simplify_args_->remote, /*server_required=*/false);
  AddUploadFlags(*simplify_, simplify_args_->remote);
#endif

  sample_ = app.add_subcommand("sample", "Sample a triangle mesh's surface uniformly by area");
  sample_->add_option("mesh", sample_args_->mesh, "Mesh: OFF or PLY with faces")->required();
  sample_->add_option("output", sample_args_->output, "Cloud to write (binary PLY)")
      ->required()
      ->check(NonEmptyPath());
  AddCountOption(*sample_, "--points", sample_args_->points, "Number of points")->required();
  AddWholeOption(*sample_, "--seed", sample_args_->seed, "Seed (default 1)", 0,
                 std::numeric_limits<uint64_t>::max());

  info_ = app.add_subcommand("info", "Format, point count, attributes and bounding box of a cloud");
  info_->add_option("file", info_args_->file, "Cloud: PLY, XYZ, OFF or .pcmz")->required();
  info_->add_flag("--json", info_args_->json, "Print as JSON");
  cloud_commands_ = std::make_shared<CloudCommands>(app);
  codec_commands_ = std::make_shared<CodecCommands>(app);
#ifdef PCM_NETWORK
  service_commands_ = std::make_shared<ServiceCommands>(app);
#else
  app.footer(
      "pcm serve, pcm health and --server ADDR (on simplify, refine and compare) are run by "
      "pcm-net, installed beside pcm: see pcm-net --help.");
#endif
  app.require_subcommand(1);
}

namespace {

int RunSimplify(auto& a, const std::atomic<bool>* cancelled) {
  if (a.target_points > 0) a.options.target_points = a.target_points;
  a.options.classify.use_plane_fit = !a.no_plane_fit;
  if (Status s = ValidateSimplifyOptions(a.options); !s.ok()) return UsageFailure(s);
#ifdef PCM_NETWORK
  if (!a.remote.server.empty()) {
    if (Status s = CheckNoEngineFlagsWithServer(a.engine); !s.ok()) return UsageFailure(s);
    return RunRemoteSimplify(a.input, a.output, a.output_flags, a.options, a.threads, a.json,
                             a.remote);
  }
#endif
  const EngineOptions engine = PrepareLocalEngine(a.engine);
  SimplifyStats stats;  // the job's, for the report
  const int code = RunLocalJob(
      "simplify", a.input, a.output, a.output_flags, ReadOptions{.read_normals = false}, a.json,
      a.threads, cancelled,
      [&](PointSource& source, const SinkFactory& sink, const JobContext& context) {
        auto summary = RunSimplifyJob(source, sink, a.options, context, engine);
        if (summary.ok()) stats = summary->stats;
        return summary;
      },
      SummaryJson, SummaryText);
  if (code != 0) return code;
  if (a.report) {
    // The comparison holds both clouds whole: a limit that cannot hold them refuses it, with the
    // output written.
    if (Status fits = CheckComparisonFits(engine, stats.input_points, stats.output_points);
        !fits.ok()) {
      return Fail(fits.WithContext("--report (" + a.output + " is written; `pcm compare " +
                                   a.input + " " + a.output + "` compares them without a limit)"));
    }
    Vec3d input_origin = Vec3d::Zero(), compact_origin = Vec3d::Zero();
    auto input = ReadPointFile(a.input, {}, &input_origin);
    if (!input.ok()) return Fail(input.status());
    auto compact = ReadPointFile(a.output, {}, &compact_origin);
    if (!compact.ok()) return Fail(compact.status());
    IntoOriginalFrame(input_origin, *compact, compact_origin, nullptr);
    CompareOptions compare;
    compare.mode = CompareMode::kCompact;
    return PrintComparison(*input, *compact, nullptr, compare, a.json, a.threads);
  }
  return 0;
}

int RunSample(const auto& a, const std::atomic<bool>* cancelled) {
  if (Status writable = CheckOutputPath(a.output); !writable.ok()) return Fail(writable);
  const std::filesystem::path output(a.output);
  if (Status room = CheckFreeSpace(
          {{output.has_parent_path() ? output.parent_path() : ".", a.points * kPlyPointBytes,
            fmt::format("{}: {} points", a.output, a.points)}});
      !room.ok()) {
    return Fail(room);
  }
  auto mesh = ReadMesh(a.mesh);
  if (!mesh.ok()) return Fail(mesh.status());
  auto source = OpenSurfaceSampler(*mesh, a.points, a.seed);
  if (!source.ok()) return Fail(source.status().WithContext(a.mesh));
  auto sink = OpenPlyWriter(a.output, PlyWriteOptions{{.normals = true},
                                                      {"sampled by pcm sample from " + a.mesh,
                                                       "pcm seed " + std::to_string(a.seed)}});
  if (!sink.ok()) return Fail(sink.status());
  ProgressBar bar(true);
  uint64_t done = 0;
  while (true) {
    if (cancelled != nullptr && cancelled->load()) {
      return Fail(CancelledError("sample cancelled after " + std::to_string(done) + " points"));
    }
    auto chunk = (*source)->Next();
    if (!chunk.ok()) return Fail(chunk.status());
    if (chunk->empty()) break;
    if (Status s = (*sink)->Write(*chunk); !s.ok()) return Fail(s);
    done += chunk->size();
    bar.Update(Progress{Phase::kWrite, done, a.points});
  }
  if (Status s = (*sink)->Commit(); !s.ok()) return Fail(s);
  std::cout << fmt::format("pcm sample: {} points of {} ({} faces) -> {}\n", done, a.mesh,
                           mesh->faces.size(), a.output);
  return 0;
}

// What `pcm info` adds for a .pcmz file: the codec's fields.
struct PcmzFacts {
  codec::PcmzHeader header;
  uint64_t bytes = 0;
};

int RunInfo(const auto& a) {
  auto source = OpenPointFile(a.file);
  if (!source.ok()) return Fail(source.status());
  const CloudInfo info = (*source)->info();
  Box3f box;
  uint64_t count = 0;
  while (true) {
    auto chunk = (*source)->Next();
    if (!chunk.ok()) return Fail(chunk.status());
    if (chunk->empty()) break;
    box.Extend(BoundingBox(chunk->positions()));
    count += chunk->size();
  }
  std::optional<PcmzFacts> pcmz;
  if (const auto* file = dynamic_cast<const PcmzFileSource*>(source->get())) {
    pcmz = PcmzFacts{file->header(), file->file_bytes()};
  }
  std::string attributes = "x y z";
  if (info.attributes.normals) attributes += ", normals";
  if (info.attributes.features) attributes += ", feature";
  if (a.json) {
    nlohmann::json j = {{"file", a.file},
                        {"format", info.format},
                        {"points", count},
                        {"normals", info.attributes.normals},
                        {"features", info.attributes.features},
                        {"bbox_min", {box.min.x(), box.min.y(), box.min.z()}},
                        {"bbox_max", {box.max.x(), box.max.y(), box.max.z()}},
                        {"diagonal", box.Diagonal()},
                        {"comments", info.comments}};
    if (pcmz) {
      const codec::PcmzHeader& h = pcmz->header;
      j["pcmz"] = {{"version", h.version},
                   {"bytes", pcmz->bytes},
                   {"bits_per_point", 8.0 * pcmz->bytes / count},
                   {"step", h.format.step},
                   {"normal_tolerance_degrees", h.format.normals.tolerance_degrees},
                   {"original_points", h.original_points},
                   {"block_points", h.max_block_points},
                   {"origin", {h.origin.x(), h.origin.y(), h.origin.z()}}};
      if (h.original_points > 0) {
        j["pcmz"]["bits_per_original_point"] = 8.0 * pcmz->bytes / h.original_points;
      }
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("{}\n  format      {}\n  points      {}\n  attributes  {}\n", a.file,
                           info.format, count, attributes)
            << fmt::format(
                   "  bbox min    {:.6g} {:.6g} {:.6g}\n  bbox max    {:.6g} {:.6g} {:.6g}\n",
                   box.min.x(), box.min.y(), box.min.z(), box.max.x(), box.max.y(), box.max.z())
            << fmt::format("  diagonal    {:.6g}\n", box.Diagonal());
  if (pcmz) {
    const codec::PcmzHeader& h = pcmz->header;
    std::cout << fmt::format("  size        {} bytes, {:.3f} bits a point\n", pcmz->bytes,
                             8.0 * pcmz->bytes / count);
    if (h.original_points > 0) {
      std::cout << fmt::format("  original    {} points ({:.3f} bits an original point)\n",
                               h.original_points, 8.0 * pcmz->bytes / h.original_points);
    }
    std::cout << fmt::format("  grid step   {:.6g}\n", h.format.step);
    if (h.format.planes.normals) {
      std::cout << fmt::format("  normals     within {:g}°\n", h.format.normals.tolerance_degrees);
    }
    if (h.origin != Vec3d::Zero()) {
      std::cout << fmt::format("  origin      {:.17g} {:.17g} {:.17g}\n", h.origin.x(),
                               h.origin.y(), h.origin.z());
    }
  }
  for (const std::string& c : info.comments) std::cout << "  comment     " << c << "\n";
  return 0;
}

}  // namespace

bool Commands::StopsWhenCancelled() const {
  if (simplify_->parsed()) {
#ifdef PCM_NETWORK
    return simplify_args_->remote.server.empty();
#else
    return true;
#endif
  }
  if (cloud_commands_->selected()) return cloud_commands_->StopsWhenCancelled();
  return sample_->parsed() || codec_commands_->selected();
}

int Commands::RunSelected(const std::atomic<bool>* cancelled) {
  if (simplify_->parsed()) return RunSimplify(*simplify_args_, cancelled);
  if (sample_->parsed()) return RunSample(*sample_args_, cancelled);
  if (info_->parsed()) return RunInfo(*info_args_);
  if (cloud_commands_->selected()) return cloud_commands_->Run(cancelled);
  if (codec_commands_->selected()) return codec_commands_->Run(cancelled);
#ifdef PCM_NETWORK
  if (service_commands_->selected()) return service_commands_->Run();
#endif
  return 1;
}

}  // namespace pcm::client
