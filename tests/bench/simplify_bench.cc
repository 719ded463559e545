// Simplify benchmark: samples the bunny at each size, then runs `pcm simplify --rate 0.1` as a
// user would (binary PLY in, binary PLY out) in a child process, and reports wall time, input
// points per second, the child's peak resident memory and the achieved rate.
//
// Then the same job through the server on loopback: `pcm serve` and `pcm simplify --server` as
// two child processes. It reports the wall time of each path and their throughput ratio (target:
// remote >= 0.8 x in process), the time to the first output chunk, the server's peak resident
// memory, the bytes on the wire per input point (serialized messages both ways), and checks that
// both outputs are the same bytes.
//
// Then the scale series for the tiled engine (scale_series.h): 1 M, 10 M and 50 M points (or
// --scale LIST) with --memory-limit 512M, and 10 M points as one tile against tiles.
//
// Usage: pcm_bench [POINTS...] [--scale POINTS,POINTS,...] [--scale-only] (bench_support.h).
// Samples are kept in $TMPDIR/pcm-bench-inputs between runs; the rest is removed. Exits 1 when a
// job could not run, 2 when a target was missed.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/mesh_file.h"
#include "tests/bench/bench_support.h"
#include "tests/bench/sampled_input.h"
#include "tests/bench/scale_series.h"

namespace {

using pcm::bench::ChildRun;
using pcm::bench::MedianRun;
using pcm::bench::ReadText;
using pcm::bench::RunChild;

constexpr int kRuns = 3;
constexpr uint64_t kRatioTargetPoints = 10'000'000;

// A child started in the background with stdout to a file.
struct Background {
  pid_t pid = -1;
};

Background StartChild(const std::vector<std::string>& args, const std::string& stdout_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(stdout_path.c_str(), "w", stdout)) _exit(127);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return {pid};
}

// Waits for `pcm serve` to print its address.
std::string WaitForAddress(const std::string& stdout_path) {
  const std::string prefix = "pcm serve: listening on ";
  for (int i = 0; i < 500; ++i) {
    const std::string text = ReadText(stdout_path);
    const size_t at = text.find(prefix), end = text.find('\n', at);
    if (at != std::string::npos && end != std::string::npos) {
      return text.substr(at + prefix.size(), end - at - prefix.size());
    }
    usleep(10'000);
  }
  return "";
}

struct RemoteFigures {
  bool ok = false;
  double seconds = 0;
  double first_chunk = 0;
  double server_peak_mb = 0;
  double wire_bytes_per_point = 0;
  bool identical = false;
};

// Runs the job through `pcm serve` on loopback; `local_output` is the in-process result.
RemoteFigures RunRemote(const std::filesystem::path& dir, const std::string& input, uint64_t n,
                        const std::string& local_output) {
  RemoteFigures figures;
  const std::string serve_out = (dir / ("serve-" + std::to_string(n) + ".out")).string();
  std::filesystem::remove(serve_out);
  const Background serve = StartChild(
      {PCM_BINARY, "serve", "--listen", "127.0.0.1:0", "--work-dir", (dir / "work").string()},
      serve_out);
  const std::string address = WaitForAddress(serve_out);
  if (!address.empty()) {
    const std::string output = (dir / "remote.ply").string();
    const std::string json = (dir / "remote.json").string();
    const ChildRun run = RunChild(
        {PCM_BINARY, "simplify", input, output, "--rate", "0.1", "--json", "--server", address},
        json);
    if (run.exit_code == 0) {
      const auto summary = nlohmann::json::parse(ReadText(json));
      const auto& remote = summary["remote"];
      figures.ok = true;
      figures.seconds = run.seconds;
      figures.first_chunk = remote["seconds_to_first_chunk"].get<double>();
      figures.wire_bytes_per_point =
          (remote["bytes_sent"].get<double>() + remote["bytes_received"].get<double>()) / n;
      figures.identical = ReadText(output) == ReadText(local_output);
    } else {
      std::fprintf(stderr, "pcm simplify --server failed (%d): %s\n", run.exit_code,
                   ReadText(json).c_str());
    }
    std::filesystem::remove(output);
  }
  kill(serve.pid, SIGTERM);
  int status = 0;
  rusage usage{};
  wait4(serve.pid, &status, 0, &usage);
  figures.server_peak_mb = usage.ru_maxrss / 1024.0;
  return figures;
}

struct LocalRun {
  uint64_t n;
  double seconds;
};

struct LocalTable {
  std::vector<LocalRun> runs;
  int failures = 0;  // targets missed
};

// The in-process table at each size; the outputs stay in `dir` as local-<n>.ply for the remote
// table. Nullopt when a job could not run.
std::optional<LocalTable> RunLocalTable(const pcm::TriangleMesh& mesh,
                                        const std::vector<uint64_t>& sizes,
                                        const std::filesystem::path& dir) {
  LocalTable table;
  std::printf(
      "pcm simplify --rate 0.1 on the bunny sampled uniformly (binary PLY x y z in, "
      "binary PLY out), %ld cores; the median of %d runs, with the largest peak memory\n",
      sysconf(_SC_NPROCESSORS_ONLN), kRuns);
  std::printf("%12s %9s %14s %11s %12s %9s  %s\n", "points", "wall s", "input pts/s", "peak MB",
              "bytes/point", "rate", "targets (>= 2M pts/s, < 3 x 12 B/point)");
  for (uint64_t n : sizes) {
    const auto input = pcm::bench::SampledBunny(mesh, n, pcm::bench::InputCacheDir());
    const std::string output = (dir / "compact.ply").string();
    const std::string json = (dir / "summary.json").string();
    if (!input.ok()) {
      std::fprintf(stderr, "%s\n", input.status().ToString().c_str());
      return std::nullopt;
    }
    const ChildRun run =
        MedianRun({PCM_BINARY, "simplify", *input, output, "--rate", "0.1", "--json"}, json, kRuns);
    const std::string text = ReadText(json);
    if (run.exit_code != 0) {
      std::fprintf(stderr, "pcm simplify failed (%d): %s\n", run.exit_code, text.c_str());
      return std::nullopt;
    }
    const auto summary = nlohmann::json::parse(text);
    const double per_second = n / run.seconds;
    const double peak_mb = run.peak_rss_kb / 1024.0;
    const double bytes_per_point = run.peak_rss_kb * 1024.0 / n;
    const bool fast = per_second >= 2e6, small = bytes_per_point < 36;
    table.failures += !fast + !small;
    std::printf("%12lu %9.2f %14.0f %11.1f %12.1f %8.2f%%  %s %s\n", n, run.seconds, per_second,
                peak_mb, bytes_per_point, 100 * summary["achieved_rate"].get<double>(),
                fast ? "speed ok" : "SPEED BELOW TARGET",
                small ? "memory ok" : "MEMORY ABOVE TARGET");
    table.runs.push_back({n, run.seconds});
    std::filesystem::rename(output, dir / ("local-" + std::to_string(n) + ".ply"));
  }
  return table;
}

// The same jobs through the server; removes the local outputs. The targets missed, or nullopt
// when the server path could not run.
std::optional<int> RunRemoteTable(const std::vector<LocalRun>& local_runs,
                                  const std::filesystem::path& dir) {
  int failures = 0;
  std::printf("\nthe same through `pcm serve` on loopback (`pcm simplify --server`)\n");
  std::printf("%12s %9s %9s %9s %13s %15s %11s  %s\n", "points", "local s", "remote s", "ratio",
              "first chunk s", "server peak MB", "wire B/pt",
              "target (ratio >= 0.8 at 10 M points)");
  for (const LocalRun& local : local_runs) {
    const std::string input =
        (pcm::bench::InputCacheDir() / ("bunny-" + std::to_string(local.n) + ".ply")).string();
    const std::string local_output = (dir / ("local-" + std::to_string(local.n) + ".ply")).string();
    const RemoteFigures remote = RunRemote(dir, input, local.n, local_output);
    if (!remote.ok) return std::nullopt;
    const double ratio = local.seconds / remote.seconds;  // remote throughput / in-process
    // The target is for 10 M points. Smaller jobs pay a fixed cost that weighs more:
    // starting pcm-net with its gRPC libraries (~40 ms) and opening the channel.
    const bool has_target = local.n >= kRatioTargetPoints;
    const bool fast = !has_target || ratio >= 0.8;
    failures += !fast + !remote.identical;
    std::printf("%12lu %9.2f %9.2f %9.2f %13.2f %15.1f %11.2f  %s%s\n", local.n, local.seconds,
                remote.seconds, ratio, remote.first_chunk, remote.server_peak_mb,
                remote.wire_bytes_per_point,
                !has_target ? "no target below 10 M"
                : fast      ? "speed ok"
                            : "SPEED BELOW TARGET",
                remote.identical ? ", output identical" : ", OUTPUT DIFFERS");
    std::filesystem::remove(local_output);
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  const pcm::bench::BenchArgs args = pcm::bench::ParseBenchArgs(argc, argv);
  if (!args.error.empty()) {
    std::fprintf(stderr, "pcm_bench: %s\n", args.error.c_str());
    return 1;
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pcm-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto mesh = pcm::ReadMesh(std::string(PCM_TEST_DATA_DIR) + "/bunny.off");
  if (!mesh.ok()) {
    std::fprintf(stderr, "%s\n", mesh.status().ToString().c_str());
    return 1;
  }
  int failures = 0;
  if (!args.scale_only) {
    const std::optional<LocalTable> local = RunLocalTable(*mesh, args.sizes, dir);
    const std::optional<int> remote = local ? RunRemoteTable(local->runs, dir) : std::nullopt;
    if (!remote) {
      std::filesystem::remove_all(dir);
      return 1;
    }
    failures += local->failures + *remote;
  }
  failures += pcm::bench::RunScaleSeries(
      *mesh, {.sizes = args.scale, .input_dir = pcm::bench::InputCacheDir(), .work_dir = dir});
  std::filesystem::remove_all(dir);
  return failures == 0 ? 0 : 2;
}
