#include "tests/bench/scale_series.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/bench/bench_support.h"
#include "tests/bench/sampled_input.h"

namespace pcm::bench {

namespace {

constexpr const char* kSeriesLimit = "512M";
// Targets. Peak RSS: under the 512 MB limit plus 150 MB for the process and its buffers, counted
// in bytes (662e6 B = 631.3 MiB), at every size: memory stays flat as the cloud grows.
constexpr double kMaxPeakRssBytes = 662e6;
constexpr double kMinPointsPerSecond = 2e6;  // at every size
constexpr double kMinThroughputRatio = 0.8;  // the largest size's points/s over the smallest's

constexpr uint64_t kMedianUpTo = 10'000'000;  // up to this: the median of 3 runs; above: 1 run
constexpr uint64_t kPairPoints = 10'000'000;
constexpr const char* kOneTileLimit = "4G";
constexpr const char* kTiledLimit = "160M";
constexpr double kMiB = 1024.0 * 1024.0;

int RunsFor(uint64_t points) { return points <= kMedianUpTo ? 3 : 1; }

const char* Met(bool met) { return met ? "met" : "MISSED"; }

// One job's figures over its runs.
struct JobFigures {
  uint64_t points = 0;
  int runs = 0;
  double seconds = 0;          // median wall time, fork to wait4
  double first_output = 0;     // median of the child's "read" + "first_output" seconds
  double peak_rss_bytes = 0;   // the largest of the runs (wait4's ru_maxrss)
  double peak_disk_bytes = 0;  // the largest of the runs (the summary's peak_disk_bytes)
  uint64_t tiles = 0;

  double PointsPerSecond() const { return points / seconds; }
};

// Runs `pcm simplify input output --rate 0.1 --memory-limit limit --work-dir dir --json` `runs`
// times. Nullopt when a run fails (reported on stderr); the runs after it are skipped.
std::optional<JobFigures> RunJob(const std::string& input, uint64_t points,
                                 const std::string& output, const char* limit,
                                 const std::filesystem::path& dir, int runs) {
  const std::string json_path = (dir / "summary.json").string();
  const std::vector<std::string> args = {
      PCM_BINARY,       "simplify", input,        output,       "--rate", "0.1",
      "--memory-limit", limit,      "--work-dir", dir.string(), "--json"};
  JobFigures job{.points = points, .runs = runs};
  std::vector<double> seconds, first_output;
  for (int i = 0; i < runs; ++i) {
    const ChildRun run = RunChild(args, json_path);
    const std::string text = ReadText(json_path);
    const auto summary = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (run.exit_code != 0 || summary.is_discarded()) {
      std::fprintf(stderr, "pcm simplify --memory-limit %s %s failed (exit %d): %s\n", limit,
                   input.c_str(), run.exit_code, text.c_str());
      return std::nullopt;
    }
    const auto& times = summary.at("seconds");
    seconds.push_back(run.seconds);
    first_output.push_back(times.at("read").get<double>() + times.at("first_output").get<double>());
    job.peak_rss_bytes = std::max(job.peak_rss_bytes, run.peak_rss_kb * 1024.0);
    job.peak_disk_bytes =
        std::max(job.peak_disk_bytes, summary.at("peak_disk_bytes").get<double>());
    job.tiles = summary.at("tiles").get<uint64_t>();
  }
  job.seconds = Median(seconds);
  job.first_output = Median(first_output);
  return job;
}

// One size of the series, its output removed after; nullopt when sampling or the job failed.
std::optional<JobFigures> SeriesJob(const TriangleMesh& mesh, uint64_t points,
                                    const ScaleOptions& options) {
  const Result<std::string> input = SampledBunny(mesh, points, options.input_dir);
  if (!input.ok()) {
    std::fprintf(stderr, "%s\n", input.status().ToString().c_str());
    return std::nullopt;
  }
  const std::string output = (options.work_dir / "scale.ply").string();
  std::optional<JobFigures> job =
      RunJob(*input, points, output, kSeriesLimit, options.work_dir, RunsFor(points));
  std::filesystem::remove(output);
  return job;
}

void PrintSeriesHeader(const ScaleOptions& options) {
  std::printf(
      "\nscale series: pcm simplify --rate 0.1 --memory-limit %s --work-dir %s; the median of "
      "3 runs up to %lu points, 1 run above, with the largest peaks. first out: the child's own "
      "seconds from its start to its first output points (read + first_output in its JSON)\n",
      kSeriesLimit, options.work_dir.c_str(), (unsigned long)kMedianUpTo);
  std::printf("%12s %6s %5s %9s %14s %13s %14s %12s  %s\n", "points", "tiles", "runs", "wall s",
              "input pts/s", "peak RSS MiB", "peak disk MiB", "first out s",
              "targets (peak RSS < 662e6 B, >= 2 M pts/s)");
}

// Prints the row; returns the targets it misses.
int PrintSeriesRow(const JobFigures& job) {
  const bool small = job.peak_rss_bytes < kMaxPeakRssBytes;
  const bool fast = job.PointsPerSecond() >= kMinPointsPerSecond;
  std::printf("%12lu %6lu %5d %9.2f %14.0f %13.1f %14.1f %12.2f  memory %s, speed %s\n",
              (unsigned long)job.points, (unsigned long)job.tiles, job.runs, job.seconds,
              job.PointsPerSecond(), job.peak_rss_bytes / kMiB, job.peak_disk_bytes / kMiB,
              job.first_output, Met(small), Met(fast));
  return !small + !fast;
}

const JobFigures* RowOf(const std::vector<JobFigures>& rows, uint64_t points) {
  for (const JobFigures& row : rows) {
    if (row.points == points) return &row;
  }
  return nullptr;
}

// The series-wide targets below the table; returns those missed.
int PrintSeriesTargets(const std::vector<JobFigures>& rows, const std::vector<uint64_t>& sizes) {
  double low = 0, high = 0;
  for (const JobFigures& row : rows) {
    low = low == 0 ? row.peak_rss_bytes : std::min(low, row.peak_rss_bytes);
    high = std::max(high, row.peak_rss_bytes);
  }
  std::printf(
      "peak RSS over the series: %.1f to %.1f MiB; target at every size < 662e6 B (the 512 MB "
      "limit + 150 MB, in bytes: %.1f MiB)\n",
      low / kMiB, high / kMiB, kMaxPeakRssBytes / kMiB);
  const auto [smallest, largest] = std::minmax_element(sizes.begin(), sizes.end());
  if (*smallest == *largest) return 0;
  const JobFigures *first = RowOf(rows, *smallest), *last = RowOf(rows, *largest);
  const double ratio = first && last ? last->PointsPerSecond() / first->PointsPerSecond() : 0;
  const bool met = ratio >= kMinThroughputRatio;
  std::printf("input pts/s at %lu points >= 0.8 x at %lu (within 20 %%): %.2f x, %s\n",
              (unsigned long)*largest, (unsigned long)*smallest, ratio, Met(met));
  return !met;
}

int RunSeries(const TriangleMesh& mesh, const ScaleOptions& options) {
  PrintSeriesHeader(options);
  std::vector<JobFigures> rows;
  int missed = 0;
  for (const uint64_t points : options.sizes) {
    const std::optional<JobFigures> job = SeriesJob(mesh, points, options);
    if (!job) {
      std::printf("%12lu  the job failed (see stderr)\n", (unsigned long)points);
      ++missed;
      continue;
    }
    missed += PrintSeriesRow(*job);
    rows.push_back(*job);
  }
  return missed + PrintSeriesTargets(rows, options.sizes);
}

void PrintPairRow(const char* limit, const std::optional<JobFigures>& job) {
  if (!job) {
    std::printf("%12s  the job failed (see stderr)\n", limit);
    return;
  }
  std::printf("%12s %6lu %9.2f %14.0f %13.1f\n", limit, (unsigned long)job->tiles, job->seconds,
              job->PointsPerSecond(), job->peak_rss_bytes / kMiB);
}

// The same cloud as one tile and forced into tiles: both must give the same bytes.
int RunPair(const TriangleMesh& mesh, const ScaleOptions& options) {
  const int runs = RunsFor(kPairPoints);
  std::printf(
      "\n10 M single tile vs tiled: %lu points, --memory-limit %s (one tile) and %s (tiles); "
      "the median of %d runs, the largest peak\n",
      (unsigned long)kPairPoints, kOneTileLimit, kTiledLimit, runs);
  std::printf("%12s %6s %9s %14s %13s\n", "memory limit", "tiles", "wall s", "input pts/s",
              "peak RSS MiB");
  const Result<std::string> input = SampledBunny(mesh, kPairPoints, options.input_dir);
  if (!input.ok()) {
    std::fprintf(stderr, "%s\n", input.status().ToString().c_str());
    return 1;
  }
  const std::string one_output = (options.work_dir / "one-tile.ply").string();
  const std::string tiled_output = (options.work_dir / "tiled.ply").string();
  const auto one = RunJob(*input, kPairPoints, one_output, kOneTileLimit, options.work_dir, runs);
  PrintPairRow(kOneTileLimit, one);
  const auto tiled = RunJob(*input, kPairPoints, tiled_output, kTiledLimit, options.work_dir, runs);
  PrintPairRow(kTiledLimit, tiled);
  const bool same = one && tiled && SameBytes(one_output, tiled_output);
  const bool split = one && tiled && one->tiles == 1 && tiled->tiles > 1;
  std::printf("outputs: %s; %s\n", same ? "same bytes" : "OUTPUTS DIFFER (or a job failed)",
              split ? "one tile against tiles" : "NOT ONE TILE AGAINST TILES");
  std::filesystem::remove(one_output);
  std::filesystem::remove(tiled_output);
  return !same + !split;
}

}  // namespace

int RunScaleSeries(const TriangleMesh& mesh, const ScaleOptions& options) {
  const int missed = RunSeries(mesh, options);
  return missed + RunPair(mesh, options);
}

}  // namespace pcm::bench
