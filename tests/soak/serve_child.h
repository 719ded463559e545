// `pcm serve` as a child process of the soak run: started on port 0, its address read from the
// line it prints, its memory and descriptors read from /proc, and always killed and reaped.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace pcm::soak {

class ServeChild {
 public:
  // Runs `binary serve --listen 127.0.0.1:0 <flags...>` with its stderr (the job log) appended to
  // `log_file`, and waits up to `seconds` for "pcm serve: listening on HOST:PORT" on its stdout.
  // UNAVAILABLE, with the log's path, when the child exits or says nothing else first.
  static Result<std::unique_ptr<ServeChild>> Start(const std::string& binary,
                                                   const std::vector<std::string>& flags,
                                                   const std::string& log_file, double seconds);
  // Kills the child (SIGKILL) if it still runs, and reaps it.
  ~ServeChild();
  ServeChild(const ServeChild&) = delete;
  ServeChild& operator=(const ServeChild&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& address() const { return address_; }

  // VmRSS of /proc/PID/status, in bytes.
  Result<uint64_t> ResidentBytes() const;
  // VmHWM, the most resident at once since the child started or the last call, in bytes; then
  // resets it (writes 5 to /proc/PID/clear_refs). A peak no sample can miss.
  Result<uint64_t> PeakResidentBytes();
  // Entries of /proc/PID/fd.
  Result<size_t> OpenDescriptors() const;

  // SIGTERM, then waits up to `seconds` for the child to exit: its exit code (128 + the signal
  // when a signal ended it). DEADLINE_EXCEEDED when it is still running (it is then killed).
  Result<int> Terminate(double seconds);

 private:
  ServeChild(pid_t pid, int stdout_fd) : pid_(pid), stdout_fd_(stdout_fd) {}
  Status ReadAddress(double seconds, const std::string& log_file);
  // The "FIELD: N kB" line of /proc/PID/status, in bytes.
  Result<uint64_t> StatusBytes(const std::string& field) const;

  pid_t pid_;
  int stdout_fd_;  // kept open for the child's life, so a later line cannot raise SIGPIPE
  bool reaped_ = false;
  std::string address_;
};

}  // namespace pcm::soak
