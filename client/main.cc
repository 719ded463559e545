// pcm (and pcm-net, built with PCM_NETWORK: the same CLI with the gRPC server and client).
#include <malloc.h>

#include <cstring>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "client/commands.h"
#include "client/flag_checks.h"
#include "client/stop_signals.h"
#ifndef PCM_NETWORK
#include "client/launcher.h"
#endif

int main(int argc, char** argv) {
  // Buffers of 1 MiB and more are mapped, and so handed back to the system when freed: a job's
  // phases free large arrays that glibc's growing threshold would otherwise keep resident.
  // (Smaller ones, such as the readers' chunks, stay in the heap and are reused.)
  mallopt(M_MMAP_THRESHOLD, 1024 * 1024);
  // Up to 1 MiB free at the heap's top stays mapped: readers free a chunk and allocate the next
  // one, and handing each back would fault its pages in again (about 10 µs a page on a VM).
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024);
#ifndef PCM_NETWORK
  // The embedded CLI runs one job on TBB's few workers: one heap for all threads lets each reuse
  // what the others freed (a worker's own arena kept about 1 MB more resident at the peak). The
  // server, with gRPC's many threads, keeps glibc's arenas.
  mallopt(M_ARENA_MAX, 1);
#endif
  auto logger = spdlog::stderr_color_mt("pcm");
  logger->set_pattern("pcm: %^%l%$: %v");
  spdlog::set_default_logger(logger);

#ifndef PCM_NETWORK
  if (pcm::client::WantsNetwork(argc, argv)) return pcm::client::RunNetworked(argv);
#endif
  CLI::App app{"pcm: makes huge point clouds small, keeping their edges and corners"};
  pcm::client::Commands commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the message (or the help, which exits 0); CLI11's own codes (104 to 109)
    // become the one documented code of a usage error.
    return app.exit(e) == 0 ? 0 : pcm::client::kUsageExitCode;
  }
  if (!commands.StopsWhenCancelled()) return commands.RunSelected();
  // Before the job starts any thread: SIGINT, SIGTERM and SIGHUP stop it, its files removed.
  const pcm::client::StopSignals signals;
  const int code = commands.RunSelected(signals.cancelled());
  if (signals.received() != 0 && code != 0) {
    spdlog::error("stopped by SIG{}; nothing was written and the job's files are removed",
                  sigabbrev_np(signals.received()));
    return signals.ExitCode();
  }
  return code;
}
