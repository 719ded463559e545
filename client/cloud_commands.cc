#include "client/cloud_commands.h"

#include <atomic>
#include <filesystem>
#include <iostream>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include "client/engine_flags.h"
#include "client/flag_checks.h"
#include "client/local_job.h"
#include "client/output_flags.h"
#include "client/progress_bar.h"
#include "client/refine_summary.h"
#include "client/space_check.h"
#include "core/compare/compare_summary.h"
#ifdef PCM_NETWORK
#include "client/remote_commands.h"
#endif
#include "client/render_options.h"
#include "core/io/mesh_file.h"
#include "core/io/origin.h"
#include "core/io/point_file.h"
#include "core/pipeline/refine_job.h"
#include "core/render/png.h"
#include "core/render/render.h"

namespace pcm::client {

struct CloudCommands::RefineArgs {
  std::string input, output;
  std::optional<double> factor;  // --factor, --target-points, --rate: one of them
  uint64_t target_points = 0;
  std::optional<double> rate;
  RefineOptions options;
  int threads = 0;
  bool json = false;
  EngineFlags engine;        // --memory-limit, --work-dir: for a run in process only
  OutputFlags output_flags;  // --format, --precision, --normal-tolerance
#ifdef PCM_NETWORK
  RemoteFlags remote;  // --server ADDR: run on a pcm server instead of in process
#endif
};

struct CloudCommands::CompareArgs {
  std::string original, test, mesh;
  std::string mode = "auto";
  int threads = 0;
  bool json = false;
#ifdef PCM_NETWORK
  RemoteFlags remote;  // --server ADDR: run on a pcm server instead of in process
#endif
};

struct CloudCommands::RenderArgs {
  std::vector<std::string> files;         // the clouds, then the PNG
  std::vector<std::string> side_by_side;  // --side-by-side A B C: the clouds; files = the PNG
  RenderFlags flags;
};

namespace {

int Fail(const Status& status) {
  spdlog::error("{}", status.ToString());
  return 1;
}

Result<CompareMode> ParseMode(const std::string& mode) {
  if (std::optional<CompareMode> named = CompareModeNamed(mode)) return *named;
  return InvalidArgumentError("--mode '" + mode + "': expected one of auto, compact, refined");
}

// What the disks must hold for a refine job of `target` points into `output`: the output (binary
// PLY; a .pcmz output's size is not known ahead) and, when the job goes round by round in tiles,
// its last round's files under the work dir, which are copied to the output.
Status CheckRefineSpace(const std::string& output, bool pcmz, uint64_t target,
                        const EngineOptions& engine, int threads) {
  const std::filesystem::path path(output);
  const bool tiled = target > RefinePlanFor(engine, target, threads).in_memory_points;
  return CheckFreeSpace(
      {{path.has_parent_path() ? path.parent_path() : ".", pcmz ? 0 : target * kPlyTaggedPointBytes,
        fmt::format("{}: the output of {} points", output, target)},
       {WorkDirParent(engine), tiled ? target * kPlyTaggedPointBytes : 0,
        fmt::format("{}: the last round's files", WorkDirParent(engine).string())}});
}

int RunRefine(auto& a, const std::atomic<bool>* cancelled) {
  RefineOptions options = a.options;
  options.factor = a.factor;
  if (a.target_points > 0) options.target_points = a.target_points;
  options.rate = a.rate;
  Status size = ValidateRefineOptions(options);
  if (!options.factor && !options.target_points && !options.rate) {
    size =
        InvalidArgumentError("give the output size: one of --factor, --target-points and --rate");
  }
#ifdef PCM_NETWORK
  if (!a.remote.server.empty()) {
    if (Status s = CheckNoEngineFlagsWithServer(a.engine); !s.ok()) return UsageFailure(s);
    if (!size.ok()) return UsageFailure(size);
    return RunRemoteRefine(a.input, a.output, a.output_flags, options, a.threads, a.json, a.remote);
  }
#endif
  if (!size.ok()) return UsageFailure(size);
  const EngineOptions engine = PrepareLocalEngine(a.engine);
  return RunLocalJob(
      "refine", a.input, a.output, a.output_flags, ReadOptions{}, a.json, a.threads, cancelled,
      [&](PointSource& source, const SinkFactory& sink,
          const JobContext& context) -> Result<RefineJobSummary> {
        // A target beyond what the job can hold is refused before any work.
        PCM_ASSIGN_OR_RETURN(const std::optional<uint64_t> target,
                             PlannedRefineTarget(options, source.info()));
        if (target) {
          PCM_RETURN_IF_ERROR(CheckRefineSpace(a.output, *WritesPcmz(a.output, a.output_flags),
                                               *target, engine, a.threads));
        }
        return RunRefineJob(source, sink, options, context, engine);
      },
      RefineJson, RefineText);
}

int RunCompare(const auto& a) {
  auto mode = ParseMode(a.mode);
  if (!mode.ok()) return UsageFailure(mode.status());
#ifdef PCM_NETWORK
  if (!a.remote.server.empty()) {
    return RunRemoteCompare(a.original, a.test, a.mesh, *mode, a.json, a.remote);
  }
#endif
  Vec3d original_origin = Vec3d::Zero(), test_origin = Vec3d::Zero();
  auto original = ReadPointFile(a.original, {}, &original_origin);
  if (!original.ok()) return Fail(original.status());
  auto test = ReadPointFile(a.test, {}, &test_origin);
  if (!test.ok()) return Fail(test.status());
  std::optional<TriangleMesh> mesh;
  if (!a.mesh.empty()) {
    auto read = ReadMesh(a.mesh);
    if (!read.ok()) return Fail(read.status());
    mesh = std::move(*read);
  }
  IntoOriginalFrame(original_origin, *test, test_origin, mesh ? &*mesh : nullptr);
  CompareOptions options;
  options.mode = *mode;
  if (!a.json) std::cout << fmt::format("pcm compare: {} against {}\n", a.test, a.original);
  return PrintComparison(*original, *test, mesh ? &*mesh : nullptr, options, a.json, a.threads);
}

int RunRender(const auto& a) {
  auto options = MakeRenderOptions(a.flags);
  if (!options.ok()) return Fail(options.status());
  std::vector<std::string> inputs = a.side_by_side;
  if (inputs.empty()) inputs.assign(a.files.begin(), a.files.end() - 1);
  if (inputs.empty() || (!a.side_by_side.empty() && a.files.size() != 1)) {
    return UsageFailure(InvalidArgumentError(
        "give the clouds and then the PNG (pcm render IN [IN ...] OUT.png), or the PNG and "
        "--side-by-side A B C"));
  }
  const std::string& png = a.files.back();
  std::vector<PointBatch> clouds;
  std::vector<std::string> captions;
  Vec3d first_origin = Vec3d::Zero();
  for (const std::string& input : inputs) {
    Vec3d origin = Vec3d::Zero();
    auto cloud = ReadPointFile(input, {}, &origin);
    if (!cloud.ok()) return Fail(cloud.status());
    if (clouds.empty()) first_origin = origin;
    Rebase(cloud->positions(), origin, first_origin);  // one frame for every panel
    captions.push_back(CaptionFor(input, cloud->size()));
    clouds.push_back(std::move(*cloud));
  }
  std::vector<const PointBatch*> panels;
  for (const PointBatch& c : clouds) panels.push_back(&c);
  auto image = RenderClouds(panels, captions, *options);
  if (!image.ok()) return Fail(image.status());
  if (Status s = WritePng(*image, png); !s.ok()) return Fail(s);
  std::cout << fmt::format("pcm render: {} cloud{} -> {} ({}x{})\n", clouds.size(),
                           clouds.size() == 1 ? "" : "s", png, image->width(), image->height());
  return 0;
}

}  // namespace

int PrintComparison(const PointBatch& original, const PointBatch& test, const TriangleMesh* mesh,
                    const CompareOptions& options, bool json, int threads) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  auto report = arena.execute([&] { return Compare(original, test, mesh, options); });
  if (!report.ok()) return Fail(report.status());
  if (json) {
    std::cout << CompareJson(*report).dump(2) << "\n";
  } else {
    std::cout << CompareText(*report);
  }
  return 0;
}

CloudCommands::CloudCommands(CLI::App& app)
    : refine_args_(std::make_shared<RefineArgs>()),
      compare_args_(std::make_shared<CompareArgs>()),
      render_args_(std::make_shared<RenderArgs>()) {
  RefineArgs& r = *refine_args_;
  refine_ = app.add_subcommand("refine", "Make a compact cloud dense again (Loop subdivision)");
  refine_
      ->add_option("input", r.input,
                   "Compact cloud with normals (as pcm simplify writes: PLY or .pcmz)")
      ->required();
  refine_->add_option("output", r.output, "Dense cloud to write (binary PLY, or .pcmz)")
      ->required()
      ->check(NonEmptyPath());
  auto* factor =
      refine_
          ->add_option_function<double>(
              "--factor", [&r](double f) { r.factor = f; }, "Output = factor × input points")
          ->check(AtLeast(1, false, "refinement only adds points"));
  auto* target =
      AddCountOption(*refine_, "--target-points", r.target_points, "Number of output points");
  auto* rate = refine_
                   ->add_option_function<double>(
                       "--rate", [&r](double f) { r.rate = f; },
                       "Output = rate × the original count the compact file records")
                   ->check(AtLeast(0, true, "it is output points / original points"));
  factor->excludes(target)->excludes(rate);
  target->excludes(rate);
  refine_
      ->add_option("--leaf-capacity", r.options.leaf_capacity,
                   "Octree leaves gathering each fan's candidates hold at most this many")
      ->capture_default_str();
  AddThreadsOption(*refine_, r.threads, "Worker threads (0 = all cores)");
  refine_->add_flag("--json", r.json, "Print the summary as JSON on stdout");
  AddEngineFlags(*refine_, r.engine);
  AddOutputFlags(*refine_, r.output_flags);
#ifdef PCM_NETWORK
  AddRemoteFlags(*refine_, r.remote, /*server_required=*/false);
#endif

  CompareArgs& c = *compare_args_;
  compare_ = app.add_subcommand(
      "compare", "How far a compact or refined cloud is from the original: distances, reports");
  compare_->add_option("original", c.original, "The original, dense cloud")->required();
  compare_->add_option("test", c.test, "The compact or refined cloud")->required();
  compare_->add_option("--mesh", c.mesh, "Also measure TEST's distances to this mesh's surface");
  compare_
      ->add_option("--mode", c.mode,
                   "auto (by point counts), compact or refined: which report to add")
      ->capture_default_str();
  AddThreadsOption(*compare_, c.threads, "Worker threads (0 = all cores)");
  compare_->add_flag("--json", c.json, "Print the report as JSON on stdout");
#ifdef PCM_NETWORK
  AddRemoteFlags(*compare_, c.remote, /*server_required=*/false);
#endif

  RenderArgs& v = *render_args_;
  render_ = app.add_subcommand(
      "render", "Draw clouds to a PNG; several inputs are drawn side by side, with captions");
  render_->add_option("files", v.files, "IN [IN ...] OUT.png, or OUT.png with --side-by-side")
      ->required()
      ->expected(1, -1)
      ->check(NonEmptyPath());
  render_
      ->add_option("--side-by-side", v.side_by_side,
                   "Clouds to draw side by side, one panel each (then FILES is the PNG)")
      ->expected(1, -1);
  render_->add_option("--color", v.flags.color, "feature, normal or height")->capture_default_str();
  render_->add_option("--size", v.flags.size, "WxH of each panel, in pixels")
      ->capture_default_str();
  render_->add_option("--view", v.flags.view, "front, side, top or iso")->capture_default_str();
  render_->add_option("--up", v.flags.up, "The model's up axis: z or y")->capture_default_str();
  AddThreadsOption(*render_, v.flags.threads, "Worker threads (0 = all cores)");
}

bool CloudCommands::selected() const {
  return refine_->parsed() || compare_->parsed() || render_->parsed();
}

bool CloudCommands::StopsWhenCancelled() const {
#ifdef PCM_NETWORK
  return refine_->parsed() && refine_args_->remote.server.empty();
#else
  return refine_->parsed();
#endif
}

int CloudCommands::Run(const std::atomic<bool>* cancelled) {
  if (refine_->parsed()) return RunRefine(*refine_args_, cancelled);
  if (compare_->parsed()) return RunCompare(*compare_args_);
  if (render_->parsed()) return RunRender(*render_args_);
  return 1;
}

}  // namespace pcm::client
