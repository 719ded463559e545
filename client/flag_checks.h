// Checks on flag values that CLI11's own conversions would let through, and how a command line
// that cannot run is answered: a usage error, exit code kUsageExitCode, before any work.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/point_limits.h"
#include "core/base/status.h"

namespace pcm::client {

// The exit code of every usage error: a flag that does not parse or is out of range, a missing
// or unknown argument, flags that do not go together (README "Exit codes").
inline constexpr int kUsageExitCode = 2;

// Logs `status` as the reason the command line cannot run; returns kUsageExitCode.
int UsageFailure(const Status& status);

// Adds an option `name` taking a count into `count`: decimal digits only, from 1 to `max`.
// Anything else is a usage error naming the option, the text and the range: "-5" (which CLI11
// would wrap to 2^64 − 5), "1e6", "18446744073709551616", a count above `max`.
CLI::Option* AddCountOption(CLI::App& command, const std::string& name, uint64_t& count,
                            const std::string& description, uint64_t max = kMaxCloudPoints);

// The same for any whole number from `min` to `max` (a seed: 0 to 2^64 − 1): "'-5' is not a whole
// number from 0 to 18446744073709551615".
CLI::Option* AddWholeOption(CLI::App& command, const std::string& name, uint64_t& value,
                            const std::string& description, uint64_t min, uint64_t max);

// Worker threads a command may ask for: 0 (all cores) to this. CLI11 takes "-1" for an int.
inline constexpr int kMaxThreads = 1024;

// Adds `--threads` into `threads`: a whole number from 0 to kMaxThreads, else a usage error
// naming the flag.
CLI::Option* AddThreadsOption(CLI::App& command, int& threads, const std::string& description);

// A check for a real-valued option: finite, and at least `min` (above it when `exclusive`);
// otherwise "V must be at least MIN: WHY" ("above MIN", "positive"), which CLI11 prefixes with the
// option's name.
CLI::Validator AtLeast(double min, bool exclusive, const std::string& why);

// A check for a path argument: not empty ("" names no file).
CLI::Validator NonEmptyPath();

}  // namespace pcm::client
