// The `pcm` subcommands: each registers its flags on the app and runs over core/.
#pragma once

#include <CLI/CLI.hpp>

namespace pcm::client {

class ServiceCommands;  // client/remote_commands.h
class CloudCommands;    // client/cloud_commands.h
class CodecCommands;    // client/codec_commands.h

// Adds the subcommands to `app`; after parsing, RunSelected runs the chosen one and returns the
// process exit code (0 success, 1 failure with a message on stderr).
class Commands {
 public:
  explicit Commands(CLI::App& app);
  int RunSelected();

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
