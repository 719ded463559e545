// Shared helpers for the test suite: bundled data paths and scratch directories.
#pragma once

#include <filesystem>
#include <string>

namespace pcm::testing {

// Path of a bundled model in tests/data, e.g. DataPath("bunny.off").
std::string DataPath(const std::string& name);

// A fresh directory under the system temp dir, removed with everything in it on destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  // Number of entries in the directory (to check nothing was left behind).
  size_t EntryCount() const;

 private:
  std::filesystem::path path_;
};

// Writes `contents` to `path` verbatim (binary).
void WriteFile(const std::string& path, const std::string& contents);
std::string ReadFileBytes(const std::string& path);

}  // namespace pcm::testing
