// Temporary outputs that a killed run left: the next run writing the same output removes those of
// gone processes of this host, and nothing else (a live process's, this process's own, another
// host's, another output's, the old unnamed form, a directory).
#include "core/base/temp_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "core/base/process_tag.h"
#include "core/io/point_file.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

namespace fs = std::filesystem;

constexpr const char* kNoSuchPid = "2147483647";  // above any pid_max

TEST(TempOutputTest, TheNameCarriesTheProcessAndStaysBesideTheTarget) {
  const std::string pattern = TempOutputPattern("/some/dir/out.ply");
  EXPECT_EQ(pattern, "/some/dir/out.ply.tmp-" + ProcessTag() + "-XXXXXX");
}

TEST(TempOutputTest, OnlyTheLeftoversOfGoneProcessesOfThisHostAreSwept) {
  testing::ScratchDir dir;
  const std::string target = dir.File("out.ply");
  auto make = [&](const std::string& name) {
    testing::WriteFile(dir.File(name), "partial");
    return dir.path() / name;
  };
  const fs::path gone = make("out.ply.tmp-" + HostTag() + "-" + kNoSuchPid + "-abcdef");
  const fs::path gone_too = make("out.ply.tmp-" + HostTag() + "-" + kNoSuchPid + "-zz9Q_1");
  const fs::path live =
      make("out.ply.tmp-" + HostTag() + "-" + std::to_string(getppid()) + "-abcdef");
  const fs::path own = make("out.ply.tmp-" + ProcessTag() + "-abcdef");
  const fs::path other_host = make(std::string("out.ply.tmp-other.host-") + kNoSuchPid + "-abcdef");
  const fs::path other_output = make("other.ply.tmp-" + HostTag() + "-" + kNoSuchPid + "-abcdef");
  const fs::path unnamed = make("out.ply.tmp-abcdef");
  const fs::path a_directory =
      dir.path() / ("out.ply.tmp-" + HostTag() + "-" + kNoSuchPid + "-dirdir");
  fs::create_directories(a_directory);

  EXPECT_EQ(SweepTempOutputs(target), 2u);
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_FALSE(fs::exists(gone_too));
  for (const fs::path& kept : {live, own, other_host, other_output, unnamed, a_directory}) {
    EXPECT_TRUE(fs::exists(kept)) << kept << " was swept";
  }
  EXPECT_EQ(SweepTempOutputs(target), 0u);
  EXPECT_EQ(SweepTempOutputs(dir.File("missing-dir/out.ply")), 0u);
}

// Through a writer: the cloud's PLY and, the same way, every output pcm writes.
TEST(TempOutputTest, WritingAnOutputSweepsWhatAKilledRunLeftBesideIt) {
  testing::ScratchDir dir;
  const std::string target = dir.File("cloud.ply");
  const std::string left = target + ".tmp-" + HostTag() + "-" + kNoSuchPid + "-Ab12Cd";
  testing::WriteFile(left, "what a SIGKILLed run had written");
  PointBatch points;
  points.Append(Vec3f(1, 2, 3));
  ASSERT_TRUE(WritePlyFile(target, points).ok());
  EXPECT_FALSE(fs::exists(left));
  EXPECT_TRUE(fs::exists(target));
  EXPECT_EQ(dir.EntryCount(), 1u);
}

}  // namespace
}  // namespace pcm
