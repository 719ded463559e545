// --memory-limit and --work-dir: the tiled engine's settings (core/pipeline/engine.h) as the
// commands that run a job in process take them, and byte sizes on the command line.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/status.h"
#include "core/pipeline/engine.h"

namespace pcm::client {

// Adds an option `name` taking a byte size as ParseByteSize reads it ("512M", "1G", "65536")
// into `bytes`; `default_text` is what --help shows. A value ParseByteSize refuses, or that
// `check` (when set) refuses, is a usage error naming the option and the value.
CLI::Option* AddByteSizeOption(CLI::App& command, const std::string& name, uint64_t& bytes,
                               const std::string& description, const std::string& default_text,
                               std::function<Status(uint64_t)> check = {});

// `pcm simplify` and `pcm refine`'s engine flags, as parsed.
struct EngineFlags {
  uint64_t memory_limit = kDefaultMemoryLimit;  // --memory-limit, at least 64 MiB
  std::string work_dir;                         // --work-dir; empty: the system temp dir
  const CLI::Option* memory_limit_option = nullptr;
  const CLI::Option* work_dir_option = nullptr;
};
void AddEngineFlags(CLI::App& command, EngineFlags& flags);

// The engine options of a job run in process. Sweeps first the job directories that killed pcm
// processes left in the work dir (SweepStaleJobDirectories).
EngineOptions PrepareLocalEngine(const EngineFlags& flags);

// OK unless an engine flag was given to a command run with --server: INVALID_ARGUMENT then,
// naming the flag (the server's own --memory-limit and --work-dir apply to its jobs).
Status CheckNoEngineFlagsWithServer(const EngineFlags& flags);

}  // namespace pcm::client
