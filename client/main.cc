// pcm: simplify dense point clouds, sample meshes, inspect files.
#include <malloc.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "client/commands.h"

int main(int argc, char** argv) {
  // Buffers of 64 KiB and more are mapped, and so handed back to the system when freed: a job's
  // phases free large arrays that a fixed threshold would otherwise keep resident.
  mallopt(M_MMAP_THRESHOLD, 64 * 1024);
  auto logger = spdlog::stderr_color_mt("pcm");
  logger->set_pattern("pcm: %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App app{"pcm: makes huge point clouds small, keeping their edges and corners"};
  pcm::client::Commands commands(app);
  CLI11_PARSE(app, argc, argv);
  return commands.RunSelected();
}
