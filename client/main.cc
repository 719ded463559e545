// pcm (and pcm-net, built with PCM_NETWORK: the same CLI with the gRPC server and client).
#include <malloc.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "client/commands.h"
#ifndef PCM_NETWORK
#include "client/launcher.h"
#endif

int main(int argc, char** argv) {
  // Buffers of 1 MiB and more are mapped, and so handed back to the system when freed: a job's
  // phases free large arrays that glibc's growing threshold would otherwise keep resident.
  // (Smaller ones, such as the readers' chunks, stay in the heap and are reused.)
  mallopt(M_MMAP_THRESHOLD, 1024 * 1024);
  auto logger = spdlog::stderr_color_mt("pcm");
  logger->set_pattern("pcm: %^%l%$: %v");
  spdlog::set_default_logger(logger);

#ifndef PCM_NETWORK
  if (pcm::client::WantsNetwork(argc, argv)) return pcm::client::RunNetworked(argv);
#endif
  CLI::App app{"pcm: makes huge point clouds small, keeping their edges and corners"};
  pcm::client::Commands commands(app);
  CLI11_PARSE(app, argc, argv);
  return commands.RunSelected();
}
