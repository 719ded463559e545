// Names that tell a process's temporary files and directories from those of other processes
// sharing a directory, on this host or on others (replicas on a shared volume, containers each
// with its own pid namespace), so that what a killed process left can be found and removed later.
#pragma once

#include <string>
#include <string_view>

namespace pcm {

// This host's name as it appears in those names: letters, digits and '.' kept, anything else '_'
// (so it holds no '-'); "unknown_host" when it cannot be read.
std::string HostTag();
// "<HostTag()>-<pid>" of this process.
std::string ProcessTag();
// Whether something tagged `tag` (ProcessTag's form) was left by a process that is gone: one of
// this host whose pid is not alive, or is this process's own (an earlier process with this pid,
// as a restarted container's pid 1). Another host's are never judged gone.
// REQUIRES: this process has made nothing with its own tag there yet.
bool LeftByAGoneProcess(std::string_view tag);

}  // namespace pcm
