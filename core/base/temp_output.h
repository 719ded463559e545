// The temporary file an output is written to before it is renamed onto its path:
// "<target>.tmp-<ProcessTag()>-XXXXXX" beside it. A run killed outright (SIGKILL, the OOM
// killer, a power cut) cannot remove its own; the next run writing the same output does.
#pragma once

#include <cstddef>
#include <string>

namespace pcm {

// The mkstemp pattern of `target`'s temporary file.
std::string TempOutputPattern(const std::string& target);

// Removes the temporary files of `target` that processes now gone left beside it
// (LeftByAGoneProcess; never this process's own, nor a live process's, nor another host's, nor
// files of other names); returns how many. Errors are ignored: this only tidies.
size_t SweepTempOutputs(const std::string& target);

}  // namespace pcm
