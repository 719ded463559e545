// The `pcm` executable as a user runs it: exit codes, summaries, files.
#include <cmath>
#include <cstdio>
#include <filesystem>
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

// .pcmz as a user meets it: written by simplify, read by info, decode and refine; any cloud
// through encode; a damaged file refused with no output left.
TEST(CliTest, PcmzThroughEveryCommand) {
  testing::ScratchDir dir;
  const std::string dense = dir.File("fandisk.ply"), pcmz = dir.File("fandisk-10.pcmz");
  ASSERT_EQ(Pcm("sample " + testing::DataPath("fandisk.off") + " " + dense + " --points 100000")
                .exit_code,
            0);
  CommandRun simplify = Pcm("simplify " + dense + " " + pcmz + " --rate 0.1");
  ASSERT_EQ(simplify.exit_code, 0) << simplify.out;

  CommandRun info = Pcm("info " + pcmz + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.out;
  const auto facts = nlohmann::json::parse(info.out);
  EXPECT_EQ(facts["points"], 10000);
  EXPECT_EQ(facts["format"], "pcmz 1");
  EXPECT_EQ(facts["pcmz"]["original_points"], 100000);
  EXPECT_GT(facts["pcmz"]["step"].get<double>(), 0);
  EXPECT_LT(facts["pcmz"]["bits_per_point"].get<double>(), 25.0);
  EXPECT_TRUE(facts["normals"] && facts["features"]);

  ASSERT_EQ(Pcm("decode " + pcmz + " " + dir.File("decoded.ply")).exit_code, 0);
  auto decoded = ReadPointFile(dir.File("decoded.ply"));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->size(), 10000u);
  CommandRun refine = Pcm("refine " + pcmz + " " + dir.File("refined.ply") + " --rate 1 --json");
  ASSERT_EQ(refine.exit_code, 0) << refine.out;
  EXPECT_EQ(nlohmann::json::parse(refine.out)["output_points"], 100000);

  CommandRun encode = Pcm("encode " + dense + " " + dir.File("dense.pcmz") + " --json");
  ASSERT_EQ(encode.exit_code, 0) << encode.out;
  EXPECT_EQ(nlohmann::json::parse(encode.out)["points"], 100000);
  ASSERT_EQ(Pcm("decode " + dir.File("dense.pcmz") + " " + dir.File("dense-back.ply")).exit_code,
            0);

  const std::string bytes = testing::ReadFileBytes(pcmz);
  testing::WriteFile(dir.File("cut.pcmz"), bytes.substr(0, bytes.size() * 2 / 3));
  for (const std::string& command :
       {"decode " + dir.File("cut.pcmz") + " " + dir.File("cut.ply"),
        "refine " + dir.File("cut.pcmz") + " " + dir.File("cut.ply") + " --rate 1"}) {
    CommandRun cut = Pcm(command);
    EXPECT_EQ(cut.exit_code, 1) << cut.out;
    EXPECT_NE(cut.out.find("cut.pcmz: byte "), std::string::npos) << cut.out;
    EXPECT_FALSE(std::filesystem::exists(dir.File("cut.ply"))) << command;
  }
  CommandRun wrong = Pcm("simplify " + dense + " " + dir.File("x.ply") + " --precision 0.001");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.out.find("--precision applies to .pcmz output only"), std::string::npos)
      << wrong.out;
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

  // An output that cannot be written is refused before the job starts.
  const std::string kitten = testing::DataPath("kitten.xyz");
  CommandRun nowhere = Pcm("simplify " + kitten + " " + dir.File("missing/out.ply"));
  EXPECT_EQ(nowhere.exit_code, 1);
  EXPECT_NE(nowhere.out.find("the output's directory"), std::string::npos) << nowhere.out;
  CommandRun onto_dir = Pcm("refine " + kitten + " " + dir.path().string() + " --factor 2");
  EXPECT_EQ(onto_dir.exit_code, 1);
  EXPECT_NE(onto_dir.out.find("the output is a directory"), std::string::npos) << onto_dir.out;
}

// --report holds both clouds whole: under a limit that cannot hold them it is refused after the
// job, naming the need and the limit, and the compact cloud stays written.
TEST(CliTest, AReportAboveTheMemoryLimitIsRefusedAndTheOutputKept) {
  testing::ScratchDir dir;
  const std::string dense = dir.File("bunny.ply"), compact = dir.File("bunny-10.ply");
  ASSERT_EQ(
      Pcm("sample " + testing::DataPath("bunny.off") + " " + dense + " --points 400000").exit_code,
      0);
  CommandRun report =
      Pcm("simplify " + dense + " " + compact + " --rate 0.1 --report --memory-limit 64M");
  EXPECT_EQ(report.exit_code, 1) << report.out;
  EXPECT_NE(report.out.find("RESOURCE_EXHAUSTED: --report"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("comparing 400000 with 40000 points"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("above the memory limit of 64 MiB"), std::string::npos) << report.out;
  EXPECT_EQ(report.out.find("compact vs original"), std::string::npos) << report.out;
  auto written = ReadPointFile(compact);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->size(), 40000u);

  CommandRun roomy =
      Pcm("simplify " + dense + " " + compact + " --rate 0.1 --report --memory-limit 256M");
  EXPECT_EQ(roomy.exit_code, 0) << roomy.out;
  EXPECT_NE(roomy.out.find("compact vs original"), std::string::npos) << roomy.out;
}

TEST(CliTest, RefineCompareRenderRoundTrip) {
  testing::ScratchDir dir;
  const std::string dense = dir.File("fandisk.ply"), compact = dir.File("fandisk-10.ply");
  const std::string refined = dir.File("fandisk-100.ply"), png = dir.File("trio.png");
  ASSERT_EQ(Pcm("sample " + testing::DataPath("fandisk.off") + " " + dense + " --points 200000")
                .exit_code,
            0);
  CommandRun report = Pcm("simplify " + dense + " " + compact + " --rate 0.1 --report");
  ASSERT_EQ(report.exit_code, 0) << report.out;
  EXPECT_NE(report.out.find("compact vs original"), std::string::npos) << report.out;

  // --rate 1: back to the original count, which the compact file's header records.
  CommandRun refine = Pcm("refine " + compact + " " + refined + " --rate 1 --json");
  ASSERT_EQ(refine.exit_code, 0) << refine.out;
  const auto summary = nlohmann::json::parse(refine.out);
  EXPECT_EQ(summary["input_points"], 20000);
  EXPECT_EQ(summary["output_points"], 200000);
  EXPECT_LT(std::abs(summary["extent_change"].get<double>()), 0.005);
  auto info = ReadPointFile(refined);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->size(), 200000u);
  EXPECT_TRUE(info->attributes().normals && info->attributes().features);

  CommandRun compare = Pcm("compare " + dense + " " + refined + " --mesh " +
                           testing::DataPath("fandisk.off") + " --json");
  ASSERT_EQ(compare.exit_code, 0) << compare.out;
  const auto metrics = nlohmann::json::parse(compare.out);
  EXPECT_EQ(metrics["mode"], "refined") << compare.out.substr(0, 400);

  CommandRun render = Pcm("render " + dense + " " + compact + " " + refined + " " + png +
                          " --size 200x150 --view front");
  ASSERT_EQ(render.exit_code, 0) << render.out;
  EXPECT_NE(render.out.find("600x150"), std::string::npos) << render.out;
  EXPECT_TRUE(std::filesystem::exists(png));
  CommandRun panels = Pcm("render " + dir.File("pair.png") + " --side-by-side " + compact + " " +
                          refined + " --size 100x80");
  ASSERT_EQ(panels.exit_code, 0) << panels.out;
  EXPECT_NE(panels.out.find("200x80"), std::string::npos) << panels.out;
  CommandRun alone = Pcm("render " + dir.File("none.png"));
  EXPECT_EQ(alone.exit_code, 1) << alone.out;
}

TEST(CliTest, RefineAndCompareRefuseWhatTheyCannotDo) {
  testing::ScratchDir dir;
  const std::string bare = dir.File("bare.xyz");
  testing::WriteFile(bare, "0 0 0\n1 0 0\n0 1 0\n1 1 0\n");
  CommandRun no_normals = Pcm("refine " + bare + " " + dir.File("out.ply") + " --factor 4");
  EXPECT_EQ(no_normals.exit_code, 1);
  EXPECT_NE(no_normals.out.find("no normals"), std::string::npos) << no_normals.out;
  EXPECT_FALSE(std::filesystem::exists(dir.File("out.ply")));

  const std::string with_normals = dir.File("n.xyz");
  testing::WriteFile(with_normals, "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n");
  CommandRun below =
      Pcm("refine " + with_normals + " " + dir.File("out.ply") + " --target-points 2");
  EXPECT_EQ(below.exit_code, 1);
  EXPECT_NE(below.out.find("below the input"), std::string::npos) << below.out;
  CommandRun no_count = Pcm("refine " + with_normals + " " + dir.File("out.ply") + " --rate 1");
  EXPECT_EQ(no_count.exit_code, 1);
  EXPECT_NE(no_count.out.find("original point count"), std::string::npos) << no_count.out;

  const std::string far = dir.File("far.xyz");
  testing::WriteFile(far, "100 100 100\n101 100 100\n100 101 100\n");
  CommandRun apart = Pcm("compare " + with_normals + " " + far);
  EXPECT_EQ(apart.exit_code, 1);
  EXPECT_NE(apart.out.find("INVALID_ARGUMENT"), std::string::npos) << apart.out;
}

}  // namespace
}  // namespace pcm
