#include "client/launcher.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string_view>

#include <spdlog/spdlog.h>

namespace pcm::client {

bool WantsNetwork(int argc, char** argv) {
  if (argc > 1) {
    const std::string_view command = argv[1];
    if (command == "serve" || command == "health") return true;
  }
  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--server" || arg.starts_with("--server=")) return true;
  }
  return false;
}

int RunNetworked(char** argv) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  const std::filesystem::path networked = self.parent_path() / "pcm-net";
  if (error || !std::filesystem::exists(networked)) {
    spdlog::error("this command needs pcm-net, the network part of pcm, next to {}: not found",
                  self.string());
    return 1;
  }
  argv[0] = const_cast<char*>(networked.c_str());
  execv(networked.c_str(), argv);
  spdlog::error("cannot run {}: {}", networked.string(), std::strerror(errno));
  return 1;
}

}  // namespace pcm::client
