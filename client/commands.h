// The `pcm` subcommands: each registers its flags on the app and runs over core/.
#pragma once

#include <atomic>
#include <memory>

#include <CLI/CLI.hpp>

namespace pcm::client {

class ServiceCommands;  // client/remote_commands.h
class CloudCommands;    // client/cloud_commands.h
class CodecCommands;    // client/codec_commands.h

// Adds the subcommands to `app`; after parsing, RunSelected runs the chosen one and returns the
// process exit code (0 success, 1 failure with a message on stderr, kUsageExitCode for a command
// line that cannot run: client/flag_checks.h).
class Commands {
 public:
  explicit Commands(CLI::App& app);
  // Whether the chosen command runs in process and stops when `cancelled` is set (sample,
  // simplify, refine, encode, decode): main then makes a StopSignals for it.
  bool StopsWhenCancelled() const;
  // `cancelled` (may be null): set by another thread to stop the job, which then removes its
  // temporary output and work directory and returns non-zero.
  int RunSelected(const std::atomic<bool>* cancelled = nullptr);

 private:
  struct SimplifyArgs;
  struct SampleArgs;
  struct InfoArgs;
  CLI::App* simplify_ = nullptr;
  CLI::App* sample_ = nullptr;
  CLI::App* info_ = nullptr;
  std::shared_ptr<SimplifyArgs> simplify_args_;
  std::shared_ptr<SampleArgs> sample_args_;
  std::shared_ptr<InfoArgs> info_args_;
  std::shared_ptr<ServiceCommands> service_commands_;  // serve, health
  std::shared_ptr<CloudCommands> cloud_commands_;      // refine, compare, render
  std::shared_ptr<CodecCommands> codec_commands_;      // encode, decode
};

}  // namespace pcm::client
