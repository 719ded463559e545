// How the CLI runs a job in process: open the input, show progress, write the output (binary PLY
// or .pcmz), print the summary. Shared by `pcm simplify` and `pcm refine`.
#pragma once

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "client/flag_checks.h"
#include "client/output_flags.h"
#include "client/progress_bar.h"
#include "core/base/status.h"
#include "core/io/point_file.h"
#include "core/pipeline/job.h"

namespace pcm::client {

// Whether `output` can be written, checked before a job starts rather than found when its result
// is ready: its directory must exist and be writable, and it must not be a directory itself.
inline Status CheckOutputPath(const std::string& output) {
  if (output.empty()) return InvalidArgumentError("the output path is empty: give a file name");
  const std::filesystem::path path(output);
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    return InvalidArgumentError(output + ": the output is a directory; give a file name");
  }
  if (!std::filesystem::is_directory(dir, error)) {
    return NotFoundError(output + ": the output's directory " + dir.string() + " does not exist");
  }
  if (access(dir.c_str(), W_OK) != 0) {
    return PermissionDeniedError(output + ": cannot write in " + dir.string() + ": " +
                                 std::strerror(errno));
  }
  return CheckOutputFile(output);  // not a device, FIFO, socket or link to one (core/io)
}

// Runs `run(source, sink factory, context)` on `input` into `output` as `output_flags` say, then
// prints its summary with `json_of` or `text_of` and warns when the target was not reached. The
// job stops when `cancelled` (may be null) is set. Returns the exit code (kUsageExitCode for
// output flags that do not go together).
template <typename Run, typename JsonOf, typename TextOf>
int RunLocalJob(const char* command, const std::string& input, const std::string& output,
                const OutputFlags& output_flags, ReadOptions read, bool json, int threads,
                const std::atomic<bool>* cancelled, Run run, JsonOf json_of, TextOf text_of) {
  if (const Result<bool> pcmz = WritesPcmz(output, output_flags); !pcmz.ok()) {
    return UsageFailure(pcmz.status());
  }
  auto source = OpenPointFile(input, read);
  if (!source.ok()) {
    spdlog::error("{}", source.status().ToString());
    return 1;
  }
  if (const Status writable = CheckOutputPath(output); !writable.ok()) {
    spdlog::error("{}", writable.ToString());
    return 1;
  }
  ProgressBar bar(!json);
  JobContext context;
  context.threads = threads;
  context.cancelled = cancelled;
  context.on_progress = [&](const Progress& p) { bar.Update(p); };
  auto summary = run(**source, SinkTo(output, output_flags), context);
  if (!summary.ok()) {
    spdlog::error("{}", summary.status().WithContext(input).ToString());
    return 1;
  }
  if (json) {
    std::cout << json_of(*summary).dump(2) << "\n";
  } else {
    std::cout << fmt::format("pcm {}: {} -> {}\n", command, input, output) << text_of(*summary);
  }
  if (!summary->stats.target_reached) spdlog::warn("{}", summary->stats.shortfall);
  return 0;
}

}  // namespace pcm::client
