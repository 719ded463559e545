// What the benchmarks share: their command line, running `pcm` as a child process, as a user
// would, and measuring it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pcm::bench {

// The benchmarks' command line (tests/bench/run.sh passes the same one to each):
//   [POINTS...] [--scale POINTS,POINTS,...] [--scale-only]
// POINTS are whole numbers of points. The simplify and refine tables run at `sizes`; the
// simplify bench's scale series at `scale`; --scale-only skips the simplify bench's other tables
// (the refine bench ignores --scale and --scale-only).
struct BenchArgs {
  std::vector<uint64_t> sizes = {1'000'000, 10'000'000};
  std::vector<uint64_t> scale = {1'000'000, 10'000'000, 50'000'000};
  bool scale_only = false;
  std::string error;  // non-empty when the command line is wrong: what and where
};
BenchArgs ParseBenchArgs(int argc, char** argv);

// "a,b,,c" -> {"a", "b", "", "c"}: a flag's comma-separated list, empty items kept for the caller
// to refuse.
std::vector<std::string> SplitCommas(const std::string& text);

// A flag's value that must be a positive whole number of points, into `points`: "" or an error
// naming the flag and the value.
std::string ParsePointCount(const std::string& flag, const std::string& value, uint64_t& points);

// A flag's comma-separated list of names, each one of `known`, into `names`: "" or an error naming
// the flag, the first name not known and those that are.
std::string ParseKnownNames(const std::string& flag, const std::string& text,
                            std::span<const char* const> known, std::vector<std::string>& names);

struct ChildRun {
  int exit_code = -1;
  double seconds = 0;
  long peak_rss_kb = 0;  // the child's peak resident set
};

// Runs argv (argv[0] a path) with stdout redirected to `stdout_path` and waits for it.
ChildRun RunChild(const std::vector<std::string>& args, const std::string& stdout_path);

// Runs the child `runs` times: the median wall time, the largest peak memory, and the first
// failure's exit code if any run fails (then it stops).
ChildRun MedianRun(const std::vector<std::string>& args, const std::string& stdout_path, int runs);

// The median of `values`. REQUIRES: not empty.
double Median(std::vector<double> values);

// The whole text of a file ("" when missing).
std::string ReadText(const std::string& path);

// Whether both files exist and hold the same bytes (read in blocks, never whole).
bool SameBytes(const std::string& a, const std::string& b);

}  // namespace pcm::bench
