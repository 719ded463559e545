#include "tests/bench/bench_support.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace pcm::bench {

namespace {

// A whole number of points, or false when `text` is not one.
bool ParsePoints(const std::string& text, uint64_t& points) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  points = std::strtoull(text.c_str(), nullptr, 10);
  return errno == 0 && points > 0;
}

// "1000000,10000000" into points, or an error naming the bad item.
std::string ParsePointList(const std::string& text, std::vector<uint64_t>& points) {
  points.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma - start);
    uint64_t n = 0;
    if (!ParsePoints(item, n)) {
      return "--scale: '" + item + "' in '" + text + "' is not a positive whole number of points";
    }
    points.push_back(n);
    if (comma == std::string::npos) return "";
    start = comma + 1;
  }
}

}  // namespace

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    items.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

std::string ParsePointCount(const std::string& flag, const std::string& value, uint64_t& points) {
  points = std::strtoull(value.c_str(), nullptr, 10);
  if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos || points == 0) {
    return flag + " '" + value + "' is not a positive whole number";
  }
  return "";
}

std::string ParseKnownNames(const std::string& flag, const std::string& text,
                            std::span<const char* const> known, std::vector<std::string>& names) {
  names = SplitCommas(text);
  for (const std::string& name : names) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string choices;
    for (size_t k = 0; k < known.size(); ++k) {
      choices += (k == 0 ? "" : k + 1 == known.size() ? " or " : ", ") + std::string(known[k]);
    }
    return flag + ": '" + name + "' is not " + choices;
  }
  return "";
}

BenchArgs ParseBenchArgs(int argc, char** argv) {
  BenchArgs args;
  std::vector<uint64_t> sizes;
  for (int i = 1; i < argc && args.error.empty(); ++i) {
    const std::string arg = argv[i];
    uint64_t n = 0;
    if (arg == "--scale-only") {
      args.scale_only = true;
    } else if (arg == "--scale") {
      if (i + 1 == argc) {
        args.error = "--scale needs a list of point counts, e.g. --scale 1000000,10000000";
      } else {
        args.error = ParsePointList(argv[++i], args.scale);
      }
    } else if (ParsePoints(arg, n)) {
      sizes.push_back(n);
    } else {
      args.error = "argument " + std::to_string(i) + ": '" + arg +
                   "' is neither a number of points nor --scale LIST or --scale-only";
    }
  }
  if (!sizes.empty()) args.sizes = sizes;
  return args;
}

ChildRun RunChild(const std::vector<std::string>& args, const std::string& stdout_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(stdout_path.c_str(), "w", stdout)) _exit(127);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  ChildRun run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.peak_rss_kb = usage.ru_maxrss;
  return run;
}

ChildRun MedianRun(const std::vector<std::string>& args, const std::string& stdout_path, int runs) {
  std::vector<double> seconds;
  ChildRun result;
  for (int i = 0; i < runs; ++i) {
    const ChildRun run = RunChild(args, stdout_path);
    if (run.exit_code != 0) return run;
    seconds.push_back(run.seconds);
    result.exit_code = 0;
    result.peak_rss_kb = std::max(result.peak_rss_kb, run.peak_rss_kb);
  }
  result.seconds = Median(seconds);
  return result;
}

double Median(std::vector<double> values) {
  assert(!values.empty());
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool SameBytes(const std::string& a, const std::string& b) {
  std::ifstream in_a(a, std::ios::binary), in_b(b, std::ios::binary);
  if (!in_a || !in_b) return false;
  std::vector<char> block_a(1 << 20), block_b(1 << 20);
  while (in_a && in_b) {
    in_a.read(block_a.data(), block_a.size());
    in_b.read(block_b.data(), block_b.size());
    if (in_a.gcount() != in_b.gcount() ||
        std::memcmp(block_a.data(), block_b.data(), in_a.gcount()) != 0) {
      return false;
    }
  }
  return in_a.eof() && in_b.eof();
}

}  // namespace pcm::bench
