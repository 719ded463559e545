// The `pcm` executable as a user runs it: exit codes, summaries, files.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io/point_file.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

struct CommandRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CommandRun Pcm(const std::string& args) {
  CommandRun run;
  const std::string command = std::string(PCM_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(CliTest, SampleSimplifyInfoOnTheBunny) {
  testing::ScratchDir dir;
  const std::string dense = dir.File("bunny.ply"), compact = dir.File("bunny-10.ply");
  CommandRun sample =
      Pcm("sample " + testing::DataPath("bunny.off") + " " + dense + " --points 100000");
  ASSERT_EQ(sample.exit_code, 0) << sample.out;

  CommandRun simplify = Pcm("simplify " + dense + " " + compact + " --rate 0.1 --json");
  ASSERT_EQ(simplify.exit_code, 0) << simplify.out;
  const auto summary = nlohmann::json::parse(simplify.out);
  EXPECT_EQ(summary["input_points"], 100000);
  EXPECT_EQ(summary["output_points"], 10000);
  EXPECT_NEAR(summary["achieved_rate"].get<double>(), 0.1, 1e-9);
  EXPECT_TRUE(summary["leaves_by_class"].contains("crease"));

  CommandRun text = Pcm("simplify " + dense + " " + compact + " --target-points 5000");
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("achieved 5.00 %"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("points/s"), std::string::npos);

  CommandRun info = Pcm("info " + compact);
  ASSERT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("5000"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("normals, feature"), std::string::npos) << info.out;
}

TEST(CliTest, ErrorsNameTheProblemAndExitNonZero) {
  testing::ScratchDir dir;
  const std::string bad = dir.File("bad.xyz");
  testing::WriteFile(bad, "1 2 3\n4 five 6\n");
  CommandRun run = Pcm("simplify " + bad + " " + dir.File("out.ply"));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("bad.xyz:2"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(dir.File("out.ply")));

  CommandRun missing = Pcm("info " + dir.File("nope.ply"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find("nope.ply"), std::string::npos) << missing.out;

  CommandRun usage =
      Pcm("simplify " + bad + " " + dir.File("out.ply") + " --rate 0.1 --target-points 5");
  EXPECT_NE(usage.exit_code, 0);
  CommandRun rate = Pcm("simplify " + bad + " " + dir.File("out.ply") + " --rate 2");
  EXPECT_EQ(rate.exit_code, 1);
  EXPECT_NE(rate.out.find("rate 2"), std::string::npos) << rate.out;
}

}  // namespace
}  // namespace pcm
