// Refine and compare benchmark: samples the bunny at each size (pcm sample), simplifies it to
// 10 % (pcm simplify), then times `pcm refine --rate 1` back to the full count, as a user runs it
// (binary PLY in and out, a child process): wall time, output points per second, peak resident
// memory; then the same with --memory-limit 256M, which refines an output above about 2.9 M
// points round by round in tiles on disk: its tiles, wall time, peak memory and whether its
// output is the same bytes. At 1 M points it also times `pcm compare` of the refined cloud
// against the dense one.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/bench/bench_support.h"

namespace {

using pcm::bench::ChildRun;
using pcm::bench::ReadText;
using pcm::bench::RunChild;
using pcm::bench::SameBytes;

bool Step(const ChildRun& run, const char* what, const std::string& out) {
  if (run.exit_code == 0) return true;
  std::fprintf(stderr, "%s failed (%d): %s\n", what, run.exit_code, ReadText(out).c_str());
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  // The simplify bench's command line; --scale and --scale-only are its own.
  const pcm::bench::BenchArgs args = pcm::bench::ParseBenchArgs(argc, argv);
  if (!args.error.empty()) {
    std::fprintf(stderr, "pcm_refine_bench: %s\n", args.error.c_str());
    return 1;
  }
  const std::vector<uint64_t>& sizes = args.sizes;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pcm-refine-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string mesh = std::string(PCM_TEST_DATA_DIR) + "/bunny.off";
  const std::string log = (dir / "out.txt").string();
  std::printf(
      "pcm refine --rate 1 on the bunny simplified to 10 %% (binary PLY in and out, one "
      "process)\n");
  std::printf("%12s %12s %9s %15s %11s %12s\n", "dense", "compact", "wall s", "output pts/s",
              "peak MB", "per output");
  int failures = 0;
  for (const uint64_t n : sizes) {
    const std::string dense = (dir / "dense.ply").string();
    const std::string compact = (dir / "compact.ply").string();
    const std::string refined = (dir / "refined.ply").string();
    if (!Step(RunChild({PCM_BINARY, "sample", mesh, dense, "--points", std::to_string(n)}, log),
              "pcm sample", log) ||
        !Step(RunChild({PCM_BINARY, "simplify", dense, compact, "--rate", "0.1"}, log),
              "pcm simplify", log)) {
      ++failures;
      continue;
    }
    const ChildRun run =
        RunChild({PCM_BINARY, "refine", compact, refined, "--rate", "1", "--json"}, log);
    if (!Step(run, "pcm refine", log)) {
      ++failures;
      continue;
    }
    const auto summary = nlohmann::json::parse(ReadText(log));
    const double out = summary["output_points"].get<double>();
    std::printf("%12lu %12lu %9.2f %15.0f %11.1f %10.1f B\n", (unsigned long)n,
                (unsigned long)summary["input_points"].get<uint64_t>(), run.seconds,
                out / run.seconds, run.peak_rss_kb / 1024.0, run.peak_rss_kb * 1024.0 / out);
    const std::string tiled = (dir / "refined-tiled.ply").string();
    const ChildRun small = RunChild({PCM_BINARY, "refine", compact, tiled, "--rate", "1", "--json",
                                     "--memory-limit", "256M", "--work-dir", dir.string()},
                                    log);
    if (!Step(small, "pcm refine --memory-limit 256M", log)) {
      ++failures;
      continue;
    }
    const auto tiled_summary = nlohmann::json::parse(ReadText(log));
    const bool same = SameBytes(refined, tiled);
    std::printf(
        "%12s --memory-limit 256M: %lu tiles, %.2f s wall, %.0f output pts/s, %.1f MB "
        "peak, %.0f MB peak disk, %s\n",
        "", (unsigned long)tiled_summary["tiles"].get<uint64_t>(), small.seconds,
        out / small.seconds, small.peak_rss_kb / 1024.0,
        tiled_summary["peak_disk_bytes"].get<double>() / 1e6,
        same ? "same bytes" : "DIFFERENT BYTES");
    if (!same) ++failures;
    if (n == 1'000'000) {
      const ChildRun compare =
          RunChild({PCM_BINARY, "compare", dense, refined, "--mesh", mesh, "--json"}, log);
      if (Step(compare, "pcm compare", log)) {
        const auto report = nlohmann::json::parse(ReadText(log));
        std::printf(
            "%12s pcm compare dense refined --mesh: %.2f s wall, %.1f MB peak; Chamfer "
            "%.3e of the diagonal\n",
            "", compare.seconds, compare.peak_rss_kb / 1024.0,
            report["distances"]["normalised"]["chamfer"].get<double>());
      } else {
        ++failures;
      }
    }
  }
  std::filesystem::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
