// The codec benchmark's side of `pcm`: its commands run as child processes (PCM_BINARY), as a
// user runs them, their JSON summaries read back, and `pcm compare`'s PSNRs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/base/status.h"
#include "tests/bench/bench_support.h"

namespace pcm::bench {

// Copies PCM_BINARY to `dir`/pcm, the binary RunPcm runs: so that the whole run measures one
// build, even when pcm is rebuilt meanwhile. An error names both paths.
Status CopyPcmInto(const std::filesystem::path& dir);

// Runs `dir`/pcm ARGS... with its stdout in `dir`/stdout.txt (its stderr stays the bench's). An
// error names the command, its exit code and what it printed. REQUIRES: CopyPcmInto(dir).
Result<ChildRun> RunPcm(const std::vector<std::string>& args, const std::filesystem::path& dir);

// The same, for a command given --json (not added here): its stdout parsed as JSON.
Result<nlohmann::json> RunPcmJson(const std::vector<std::string>& args,
                                  const std::filesystem::path& dir);

// A number at `path` of a JSON summary, e.g. {"seconds", "encode"}: an error naming the path
// and the command when it is missing or not a number.
Result<double> JsonNumber(const nlohmann::json& summary, const std::vector<std::string>& path,
                          const std::string& command);

// D1 (point to point) and D2 (point to plane) PSNR in dB, with the original's bounding-box
// diagonal as the peak (core/compare/cloud_distances.h); +infinity for identical clouds.
struct Quality {
  double d1_db = 0;
  double d2_db = 0;
  uint64_t test_points = 0;
};

// `pcm compare ORIGINAL TEST --json`: its psnr.d1.psnr_db, psnr.d2.psnr_db and test_points.
Result<Quality> ComparePsnr(const std::string& original, const std::string& test,
                            const std::filesystem::path& dir);

// OK when this pcm has the codec commands (`pcm encode --help` and `pcm decode --help` succeed);
// else FAILED_PRECONDITION saying so.
Status CheckPcmHasCodec(const std::filesystem::path& dir);

// The size of a file in bytes; an error naming it when it cannot be read.
Result<uint64_t> FileBytes(const std::string& path);

}  // namespace pcm::bench
