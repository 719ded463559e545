#include "core/base/process_tag.h"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>

namespace pcm {

std::string HostTag() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "unknown_host";
  std::string tag(name);
  for (char& c : tag) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.') c = '_';
  }
  return tag;
}

std::string ProcessTag() { return HostTag() + "-" + std::to_string(getpid()); }

bool LeftByAGoneProcess(std::string_view tag) {
  const size_t dash = tag.rfind('-');
  if (dash == std::string_view::npos || tag.substr(0, dash) != HostTag()) return false;
  const std::string_view digits = tag.substr(dash + 1);
  long pid = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  if (error != std::errc() || end != digits.data() + digits.size() || pid <= 0) return false;
  if (pid == getpid()) return true;
  return kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;  // else alive, or not ours
}

}  // namespace pcm
