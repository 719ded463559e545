// Rate-distortion benchmark of the .pcmz codec against Draco, on the bunny, the fandisk and the
// kitten at 1 M points each (codec_inputs.h):
//   - pcm: `pcm simplify IN C.pcmz --rate R` for R = 1, 2, 5, 10, 20 %, the compact cloud
//     decoded (`pcm decode`) and refined back (`pcm refine --rate 1`), in bits per ORIGINAL
//     point, with D1 and D2 PSNR from `pcm compare ORIGINAL TEST --json` (codec_curves.h);
//   - Draco: the dense cloud's positions at 7 to 14 bits, in process, scored the same way;
//   - the BD-rate of pcm (refined D1) against Draco over the D1 range both cover (bd_rate.h);
//   - the geometry row: `pcm encode --precision STEP` with STEP Draco's 11-bit step, against
//     Draco's 11-bit positions;
//   - the speeds of `pcm encode` / `pcm decode` against Draco, and refining from .pcmz against
//     refining from PLY (codec_speed.h).
// Prints markdown tables with each target met or MISSED.
//
// Usage: pcm_codec_bench [--points N] [--models bunny,fandisk,kitten]  (defaults: 1000000, all)
// Inputs are kept in $TMPDIR/pcm-bench-inputs; work files go to a temporary directory removed at
// the end. Exits 1 when a job could not run (a pcm without `encode` runs the Draco rows only),
// 2 when a target was missed.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/io/point_file.h"
#include "core/text/grouped.h"
#include "tests/bench/bd_rate.h"
#include "tests/bench/codec_curves.h"
#include "tests/bench/codec_inputs.h"
#include "tests/bench/codec_speed.h"
#include "tests/bench/codec_tally.h"
#include "tests/bench/draco_codec.h"
#include "tests/bench/pcm_cli.h"

namespace {

using pcm::bench::BdRatePercent;
using pcm::bench::CheckPcmHasCodec;
using pcm::bench::CodecInput;
using pcm::bench::ComparePsnr;
using pcm::bench::DracoCurve;
using pcm::bench::DracoPoint;
using pcm::bench::DracoQuantizationStep;
using pcm::bench::FileBytes;
using pcm::bench::kCodecModels;
using pcm::bench::kSpeedDracoBits;
using pcm::bench::ModelCurves;
using pcm::bench::ParseKnownNames;
using pcm::bench::ParsePointCount;
using pcm::bench::PcmRefinedCurve;
using pcm::bench::PiecewiseBdRatePercent;
using pcm::bench::Quality;
using pcm::bench::RdPoint;
using pcm::bench::RunPcm;
using pcm::bench::Tally;

constexpr double kMaxBdRatePercent = -50;

struct CodecArgs {
  uint64_t points = 1'000'000;
  std::vector<std::string> models = {std::begin(kCodecModels), std::end(kCodecModels)};
  std::string error;
};

CodecArgs ParseArgs(int argc, char** argv) {
  CodecArgs args;
  for (int i = 1; i < argc && args.error.empty(); ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--points" && has_value) {
      args.error = ParsePointCount(arg, argv[++i], args.points);
    } else if (arg == "--models" && has_value) {
      args.error = ParseKnownNames(arg, argv[++i], kCodecModels, args.models);
    } else {
      args.error =
          "argument " + std::to_string(i) + ": '" + arg + "' is not --points N or --models LIST";
    }
  }
  return args;
}

struct ModelRun {
  CodecInput input;
  ModelCurves curves;
  double draco_step = 0;  // Draco's kSpeedDracoBits quantisation step on this cloud
};

std::optional<ModelRun> RunModel(const std::string& model, const CodecArgs& args,
                                 bool pcm_has_codec, const std::filesystem::path& dir,
                                 Tally& tally) {
  auto input = pcm::bench::MakeCodecInput(model, args.points, dir);
  if (!input.ok()) {
    tally.Failed(input.status());
    return std::nullopt;
  }
  auto cloud = pcm::ReadPointFile(input->path, {.read_normals = false});
  if (!cloud.ok()) {
    tally.Failed(cloud.status());
    return std::nullopt;
  }
  ModelRun run;
  run.input = *input;
  run.draco_step = DracoQuantizationStep(cloud->positions(), kSpeedDracoBits);
  run.curves.pcm = pcm::bench::RunPcmCurve(*input, pcm_has_codec, dir, tally);
  run.curves.draco = pcm::bench::RunDracoCurve(*input, cloud->positions(), dir, tally);
  pcm::bench::PrintModelTables(*input, run.curves, tally);
  return run;
}

std::string PsnrRange(const std::vector<RdPoint>& a, const std::vector<RdPoint>& b) {
  auto range = [](const std::vector<RdPoint>& c) {
    double low = INFINITY, high = -INFINITY;
    for (const RdPoint& p : c) low = std::min(low, p.psnr_db), high = std::max(high, p.psnr_db);
    return std::make_pair(low, high);
  };
  const auto [a_low, a_high] = range(a);
  const auto [b_low, b_high] = range(b);
  char text[64];
  std::snprintf(text, sizeof text, "%.2f to %.2f dB", std::max(a_low, b_low),
                std::min(a_high, b_high));
  return text;
}

// "-61.3 %", "+2.43e+13 %" (a cubic fit gone wild) or "no overlap".
std::string PercentText(const std::optional<double>& percent) {
  if (!percent) return "no overlap";
  char text[32];
  std::snprintf(text, sizeof text, std::abs(*percent) < 1e4 ? "%+.1f %%" : "%+.2e %%", *percent);
  return text;
}

void PrintBdRates(const std::vector<ModelRun>& runs, Tally& tally) {
  std::printf(
      "\nBD-rate of pcm (refined D1 against bits per original point) against Draco (D1 against "
      "bits per point) over the D1 range both cover: ln(rate) interpolated linearly between the "
      "points (the target's: pcm's refined D1 is nearly flat above 2 %%, where the classic cubic "
      "fit of ln(rate) swings between the points), and the classic cubic beside it\n\n");
  std::printf(
      "| model | pcm rates | Draco bit depths | common D1 range | BD-rate (cubic) | BD-rate "
      "(piecewise linear) | target <= %.0f %% |\n"
      "| --- | --- | --- | --- | --- | --- | --- |\n",
      kMaxBdRatePercent);
  for (const ModelRun& run : runs) {
    const std::vector<RdPoint> pcm = PcmRefinedCurve(run.curves.pcm);
    const std::vector<RdPoint> draco = DracoCurve(run.curves.draco);
    const std::optional<double> bd = PiecewiseBdRatePercent(pcm, draco);
    std::printf("| %s | %zu | %zu | %s | %s | %s | %s |\n", run.input.model.c_str(), pcm.size(),
                draco.size(), bd ? PsnrRange(pcm, draco).c_str() : "-",
                PercentText(BdRatePercent(pcm, draco)).c_str(), PercentText(bd).c_str(),
                bd ? tally.Target(*bd <= kMaxBdRatePercent) : tally.Unmeasured());
  }
}

const DracoPoint* DracoAt(const ModelCurves& curves, int bits) {
  for (const DracoPoint& d : curves.draco) {
    if (d.bits == bits) return &d;
  }
  return nullptr;
}

// `pcm encode IN B.pcmz --precision STEP` (positions only) against Draco's positions at the
// same step; Status for a job that could not run.
pcm::Status RunGeometryRow(const ModelRun& run, const std::filesystem::path& dir, Tally& tally) {
  const DracoPoint* draco = DracoAt(run.curves, kSpeedDracoBits);
  if (draco == nullptr) return pcm::InternalError("no Draco row at 11 bits to compare with");
  const std::string pcmz = (dir / "geometry.pcmz").string();
  const std::string decoded = (dir / "geometry.ply").string();
  char step[32];
  std::snprintf(step, sizeof step, "%.9g", run.draco_step);
  std::vector<std::string> args = {"encode", run.input.path, pcmz, "--precision", step};
  if (run.input.has_normals) args.push_back("--no-normals");
  PCM_RETURN_IF_ERROR(RunPcm(args, dir).status());
  PCM_ASSIGN_OR_RETURN(const uint64_t bytes, FileBytes(pcmz));
  PCM_RETURN_IF_ERROR(RunPcm({"decode", pcmz, decoded}, dir).status());
  PCM_ASSIGN_OR_RETURN(const Quality quality, ComparePsnr(run.input.path, decoded, dir));
  std::filesystem::remove(pcmz);
  std::filesystem::remove(decoded);
  const double bits = 8.0 * bytes / run.input.points;
  std::printf(
      "\nGeometry only: `pcm encode %s.ply B.pcmz --precision STEP%s`, STEP = Draco's %d-bit "
      "step (largest bounding-box extent / (2^%d - 1)), against Draco's %d-bit positions\n\n",
      run.input.model.c_str(), run.input.has_normals ? " --no-normals" : "", kSpeedDracoBits,
      kSpeedDracoBits, kSpeedDracoBits);
  std::printf(
      "| cloud | STEP | pcm bytes | pcm bits / point | pcm D1 | Draco bytes | Draco bits / point "
      "| Draco D1 | pcm / Draco | target <= 1 |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::printf("| %s | %s | %s | %.3f | %.2f dB | %s | %.3f | %.2f dB | %.3f | %s |\n",
              run.input.model.c_str(), step, pcm::Grouped(bytes).c_str(), bits, quality.d1_db,
              pcm::Grouped(draco->bytes).c_str(), draco->bits_per_point, draco->quality.d1_db,
              bits / draco->bits_per_point, tally.Target(bits <= draco->bits_per_point));
  return pcm::Status::Ok();
}

void PrintPreamble(const CodecArgs& args) {
  double load[1] = {0};
  getloadavg(load, 1);
  std::printf(
      "Codec benchmark: .pcmz against Draco 1.5.5 at %s points a model; %ld cores, load "
      "average %.2f at the start. D1/D2: PSNR in dB, peak = the original's bounding-box "
      "diagonal (`pcm compare`).\n",
      pcm::Grouped(args.points).c_str(), sysconf(_SC_NPROCESSORS_ONLN), load[0]);
}

}  // namespace

int main(int argc, char** argv) {
  const CodecArgs args = ParseArgs(argc, argv);
  if (!args.error.empty()) {
    std::fprintf(stderr, "pcm_codec_bench: %s\n", args.error.c_str());
    return 1;
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pcm-codec-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  Tally tally;
  if (const pcm::Status copied = pcm::bench::CopyPcmInto(dir); !copied.ok()) {
    tally.Failed(copied);
    std::filesystem::remove_all(dir);
    return tally.ExitCode();
  }
  const pcm::Status codec = CheckPcmHasCodec(dir);
  if (!codec.ok()) tally.Failed(codec);
  PrintPreamble(args);
  if (!codec.ok()) {
    std::printf(
        "\nOnly Draco's tables: the pcm rows, BD-rates, geometry row and speeds need `pcm "
        "encode` and `pcm decode`, which this pcm lacks\n");
  }
  std::vector<ModelRun> runs;
  for (const std::string& model : args.models) {
    if (auto run = RunModel(model, args, codec.ok(), dir, tally)) runs.push_back(std::move(*run));
  }
  if (codec.ok()) {
    PrintBdRates(runs, tally);
    for (const ModelRun& run : runs) {
      if (run.input.model != "bunny") continue;
      const pcm::Status geometry = RunGeometryRow(run, dir, tally);
      if (!geometry.ok()) tally.Failed(geometry.WithContext("geometry row"));
      pcm::bench::RunSpeedTables(run.input, dir, tally);
    }
  }
  std::filesystem::remove_all(dir);
  std::printf("\njobs failed: %d, targets missed: %d\n", tally.failed_jobs, tally.missed_targets);
  return tally.ExitCode();
}
