// Every input checked in for a fuzz target, through the target's own entry point: the seeds
// (tests/fuzz/corpus/<target>/) are inputs the product reads, so each must succeed, and the inputs
// that once crashed a target (tests/fuzz/regressions/<target>/) must end with a clean error, which
// their file name names (for example "huge-count.INVALID_ARGUMENT"); "<name>.OK" for one that must
// be read.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fuzz/stream_targets.h"
#include "tests/fuzz/targets.h"

namespace pcm::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<Target> AllTargets() {
  std::vector<Target> all(FileTargets().begin(), FileTargets().end());
  all.insert(all.end(), StreamTargets().begin(), StreamTargets().end());
  return all;
}

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<uint8_t> Contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FuzzRegressionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<ScratchDir> made = MakeScratchDir();
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    scratch_.emplace(std::move(made.value()));
  }
  std::optional<ScratchDir> scratch_;
};

TEST_F(FuzzRegressionTest, EveryTargetHasASeedCorpus) {
  for (const Target& target : AllTargets()) {
    EXPECT_FALSE(FilesIn(fs::path(PCM_FUZZ_DIR) / "corpus" / target.name).empty()) << target.name;
  }
}

// Runs every checked-in input of `kind` ("corpus", "regressions") through its target, and `check`
// on the status it ends with.
template <typename Check>
void ForEachInput(std::string_view kind, const ScratchDir& scratch, Check check) {
  for (const Target& target : AllTargets()) {
    for (const fs::path& file : FilesIn(fs::path(PCM_FUZZ_DIR) / kind / target.name)) {
      SCOPED_TRACE(file.string());
      const std::vector<uint8_t> input = Contents(file);
      check(file, Checked(target.run(input, scratch)));
    }
  }
}

TEST_F(FuzzRegressionTest, SeedsSucceed) {
  ForEachInput("corpus", *scratch_, [](const fs::path&, const Status& status) {
    EXPECT_TRUE(status.ok()) << status.ToString();
  });
}

TEST_F(FuzzRegressionTest, CrashersEndWithTheirCleanError) {
  ForEachInput("regressions", *scratch_, [](const fs::path& file, const Status& status) {
    EXPECT_EQ(StatusCodeName(status.code()), file.extension().string().substr(1))
        << status.ToString();
  });
}

}  // namespace
}  // namespace pcm::fuzz
