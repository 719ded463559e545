// What the benchmarks share: running `pcm` as a child process, as a user would, and measuring it.
#pragma once

#include <string>
#include <vector>

namespace pcm::bench {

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

// The whole text of a file ("" when missing).
std::string ReadText(const std::string& path);

}  // namespace pcm::bench
