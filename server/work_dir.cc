#include "server/work_dir.h"

#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

#include <fmt/format.h>

#include "core/pipeline/engine.h"

namespace pcm::server {
namespace {

Status FileSystemError(const std::string& what, const std::filesystem::path& path,
                       const std::error_code& error) {
  const bool full = error == std::errc::no_space_on_device;
  return {full ? StatusCode::kResourceExhausted : StatusCode::kFailedPrecondition,
          fmt::format("work dir: cannot {} {}: {}", what, path.string(), error.message())};
}

}  // namespace

WorkDirs::WorkDirs(const std::string& root)
    : root_(root.empty() ? std::filesystem::temp_directory_path() / "pcm-work"
                         : std::filesystem::path(root)) {}

Status WorkDirs::Prepare() {
  std::error_code error;
  std::filesystem::create_directories(root_, error);
  if (error) return FileSystemError("create", root_, error);
  for (const auto& entry : std::filesystem::directory_iterator(root_, error)) {
    // "job-<tag>-<id>": only what a gone process of this host left (replicas may share the root).
    const std::string name = entry.path().filename().string();
    const size_t last_dash = name.rfind('-');
    if (name.rfind("job-", 0) != 0 || last_dash == std::string::npos || last_dash < 4) continue;
    if (!LeftByAGoneProcess(std::string_view(name).substr(4, last_dash - 4))) continue;
    std::filesystem::remove_all(entry.path(), error);
    if (error) return FileSystemError("sweep", entry.path(), error);
  }
  if (error) return FileSystemError("list", root_, error);
  return Status::Ok();
}

Result<ScopedWorkDir> WorkDirs::Create(uint64_t job_id, const std::string& description) {
  const std::filesystem::path dir = root_ / fmt::format("job-{}-{}", ProcessTag(), job_id);
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return FileSystemError("create", dir, error);
  std::ofstream out(dir / "job.txt");
  out << description << "\n";
  if (!out) {
    Remove(dir);
    return FileSystemError("write", dir / "job.txt", std::make_error_code(std::errc::io_error));
  }
  return ScopedWorkDir(dir);
}

void WorkDirs::Remove(const std::filesystem::path& dir) {
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

ScopedWorkDir& ScopedWorkDir::operator=(ScopedWorkDir&& other) noexcept {
  if (this != &other) {
    Reset();
    dir_ = std::exchange(other.dir_, {});
  }
  return *this;
}

void ScopedWorkDir::Reset() {
  if (!dir_.empty()) WorkDirs::Remove(dir_);
  dir_.clear();
}

}  // namespace pcm::server
