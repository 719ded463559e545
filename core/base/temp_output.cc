#include "core/base/temp_output.h"

#include <unistd.h>

#include <filesystem>
#include <string_view>
#include <system_error>

#include "core/base/process_tag.h"

namespace pcm {
namespace {

constexpr std::string_view kInfix = ".tmp-";
constexpr size_t kRandomSuffix = 7;  // "-XXXXXX"

}  // namespace

std::string TempOutputPattern(const std::string& target) {
  return target + std::string(kInfix) + ProcessTag() + "-XXXXXX";
}

size_t SweepTempOutputs(const std::string& target) {
  const std::filesystem::path path(target);
  const std::string prefix = path.filename().string() + std::string(kInfix);
  const std::string own = ProcessTag();
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  size_t swept = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + kRandomSuffix || name.rfind(prefix, 0) != 0) continue;
    if (name[name.size() - kRandomSuffix] != '-') continue;
    const std::string_view tag =
        std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - kRandomSuffix);
    // This process may be writing the same output from another thread.
    if (tag == own || !LeftByAGoneProcess(tag)) continue;
    std::error_code ignored;
    if (entry.is_regular_file(ignored) && std::filesystem::remove(entry.path(), ignored)) ++swept;
  }
  return swept;
}

}  // namespace pcm
