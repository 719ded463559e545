// The `pcm` executable as a user runs it: exit codes, summaries, files.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/base/point_limits.h"
#include "core/io/point_file.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

struct CommandRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

// `command` run by the shell, with its stderr in its stdout.
CommandRun Shell(const std::string& command) {
  CommandRun run;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

CommandRun Pcm(const std::string& args) { return Shell(std::string(PCM_BINARY) + " " + args); }

// `pcm ARGS`, killed after `seconds` if it has not ended by then (a run-away job then fails the
// test quickly instead of filling the disk): its exit code is 137 then.
CommandRun PcmWithin(int seconds, const std::string& args) {
  std::string command = "timeout -s KILL ";
  command += std::to_string(seconds);
  command += " ";
  command += PCM_BINARY;
  return Shell(command + " " + args);
}

// `pcm ARGS...` started as a child, its stdout and stderr in `log`.
pid_t StartPcm(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {PCM_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out, STDOUT_FILENO);
    dup2(out, STDERR_FILENO);
    // As a terminal would start it, whatever this test inherited (a background job's SIGINT is
    // ignored, and pcm keeps an inherited SIG_IGN).
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const int s : {SIGINT, SIGTERM, SIGHUP}) signal(s, SIG_DFL);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out);
  return pid;
}

// The exit code of child `pid`, or -N when signal N killed it.
int WaitFor(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// Polls `condition` every 2 ms for up to `seconds`: whether it came true.
bool WaitUntil(const std::function<bool()>& condition, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// The names in `dir` that contain `part`.
std::vector<std::string> NamesWith(const std::filesystem::path& dir, const std::string& part) {
  std::vector<std::string> names;
  std::error_code ignored;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ignored)) {
    const std::string name = entry.path().filename().string();
    if (name.find(part) != std::string::npos) names.push_back(name);
  }
  return names;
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
  EXPECT_EQ(wrong.exit_code, 2);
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
  EXPECT_EQ(usage.exit_code, 2);
  CommandRun rate = Pcm("simplify " + bad + " " + dir.File("out.ply") + " --rate 2");
  EXPECT_EQ(rate.exit_code, 2);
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
  EXPECT_EQ(alone.exit_code, 2) << alone.out;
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

// A compact fandisk of 2,000 points (20,000 sampled, simplified at 10 %) in `dir`.
std::string CompactFandisk(const testing::ScratchDir& dir) {
  const std::string dense = dir.File("fandisk.ply"), compact = dir.File("fandisk-10.ply");
  EXPECT_EQ(
      Pcm("sample " + testing::DataPath("fandisk.off") + " " + dense + " --points 20000").exit_code,
      0);
  EXPECT_EQ(Pcm("simplify " + dense + " " + compact + " --rate 0.1").exit_code, 0);
  return compact;
}

// Every command line that cannot run exits 2, before any work: flags that do not parse, are out
// of range or do not go together, missing or unknown arguments, an empty output path.
TEST(CliTest, UsageErrorsExitTwoBeforeAnyWork) {
  testing::ScratchDir dir;
  const std::string kitten = testing::DataPath("kitten.xyz"), out = dir.File("out.ply");
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{
           {"simplify " + kitten, "output is required"},
           {"simplify " + kitten + " " + out + " --no-such-flag", "--no-such-flag"},
           {"simplify " + kitten + " " + out + " --rate 0.1 --target-points 5", "excludes"},
           {"simplify " + kitten + " " + out + " --leaf-capacity many", "--leaf-capacity"},
           {"simplify " + kitten + " '' --rate 0.5", "the path is empty"},
           {"refine " + kitten + " '' --factor 2", "the path is empty"},
           {"encode " + kitten + " ''", "the path is empty"},
           {"sample " + testing::DataPath("fandisk.off") + " '' --points 10", "the path is empty"},
           {"refine " + kitten + " " + out + " --factor 0",
            "--factor: 0 must be at least 1: refinement only adds points"},
           {"refine " + kitten + " " + out + " --rate -1", "--rate: -1 must be positive"},
           {"refine " + kitten + " " + out, "one of --factor, --target-points and --rate"},
           {"refine " + kitten + " " + out + " --factor 2 --leaf-capacity 2", "leaf capacity 2"},
           {"simplify " + kitten + " " + out + " --leaf-capacity 0", "leaf"},
           {"compare " + kitten + " " + kitten + " --mode sideways", "--mode 'sideways'"},
           {"render " + dir.File("alone.png"), "give the clouds and then the PNG"},
           {"simplify " + kitten + " " + out + " --precision 0.01", "--precision applies"},
           {"nonsense", ""}}) {
    CommandRun run = PcmWithin(10, c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.out;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << c.args << "\n" << run.out;
    EXPECT_TRUE(NamesWith(dir.path(), "").empty()) << c.args << ": something was written";
  }
  EXPECT_EQ(Pcm("--help").exit_code, 0);
  EXPECT_EQ(Pcm("refine --help").exit_code, 0);
}

// Counts that would wrap (-5 is 2^64 - 5 to CLI11) or run away are refused, naming the flag,
// instead of writing until the disk is full.
TEST(CliTest, CountsThatWrapOrRunAwayAreRefusedNamingTheFlag) {
  testing::ScratchDir dir;
  const std::string fandisk = testing::DataPath("fandisk.off"), out = dir.File("out.ply");
  const std::string kitten = testing::DataPath("kitten.xyz");
  for (const char* count :
       {"-5", "18446744073709551616", "1000000000000", "1e6", "0", "4000000001", "12abc"}) {
    for (const std::string& args :
         {"sample " + fandisk + " " + out + " --points " + count,
          "refine " + kitten + " " + out + " --target-points " + count,
          "simplify " + kitten + " " + out + " --target-points " + count}) {
      CommandRun run = PcmWithin(3, args);
      EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.out;
      const std::string flag = args.substr(args.rfind(" --") + 1);
      EXPECT_NE(run.out.find(flag.substr(0, flag.find(' ')) + ": '" + std::string(count) +
                             "' is not a count from 1 to 4000000000"),
                std::string::npos)
          << args << "\n"
          << run.out;
    }
  }
  EXPECT_TRUE(NamesWith(dir.path(), "").empty()) << "something was written";
}

// Seeds, thread counts and block sizes that CLI11 would wrap or take as they are (-5 is 2^64 - 5
// as a seed; -1 threads was run as "all cores") are refused, naming the flag, before any work.
TEST(CliTest, SeedsThreadsAndBlockSizesOutOfRangeAreRefusedNamingTheFlag) {
  testing::ScratchDir dir;
  const std::string fandisk = testing::DataPath("fandisk.off"), out = dir.File("out.ply");
  const std::string kitten = testing::DataPath("kitten.xyz");
  const struct {
    std::string args, says;
  } cases[] = {
      {"simplify " + kitten + " " + out + " --seed -5",
       "--seed: '-5' is not a whole number from 0 to 18446744073709551615"},
      {"sample " + fandisk + " " + out + " --points 10 --seed 18446744073709551616",
       "--seed: '18446744073709551616' is not a whole number"},
      {"sample " + fandisk + " " + out + " --points 10 --seed 1e3", "--seed: '1e3' is not"},
      {"simplify " + kitten + " " + out + " --threads -1", "--threads: Value -1 not in range"},
      {"refine " + kitten + " " + out + " --rate 2 --threads 5000",
       "--threads: Value 5000 not in range 0 to 1024"},
      {"compare " + kitten + " " + kitten + " --threads -3", "--threads: Value -3 not in range"},
      {"encode " + kitten + " " + dir.File("out.pcmz") + " --block-points 0",
       "--block-points: '0' is not a count from 1 to 262144"},
      {"encode " + kitten + " " + dir.File("out.pcmz") + " --block-points 262145",
       "--block-points: '262145' is not a count from 1 to 262144"},
  };
  for (const auto& c : cases) {
    CommandRun run = PcmWithin(3, c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.out;
    EXPECT_NE(run.out.find(c.says), std::string::npos) << c.args << "\n" << run.out;
  }
  EXPECT_TRUE(NamesWith(dir.path(), "").empty()) << "something was written";
  // The ends of the ranges run.
  EXPECT_EQ(Pcm("simplify " + kitten + " " + out + " --seed 18446744073709551615 --threads 1024")
                .exit_code,
            0);
}

// A target beyond what the job could ever hold is refused before work starts: above the most a
// cloud holds, as --factor × input, --rate × the original count the header records, or more
// than the output's file system has free.
TEST(CliTest, TargetsBeyondWhatAJobCanHoldAreRefusedBeforeWork) {
  testing::ScratchDir dir;
  const std::string compact = CompactFandisk(dir), out = dir.File("dense.ply");
  CommandRun factor = PcmWithin(3, "refine " + compact + " " + out + " --factor 1e12");
  EXPECT_EQ(factor.exit_code, 1) << factor.out;
  EXPECT_NE(factor.out.find("factor 1e+12 × 2000 input points asks for 2e+15 points, above the "
                            "most a cloud may hold (4000000000)"),
            std::string::npos)
      << factor.out;
  CommandRun huge = PcmWithin(3, "refine " + compact + " " + out + " --factor 1e300");
  EXPECT_EQ(huge.exit_code, 1) << huge.out;
  EXPECT_NE(huge.out.find("factor 1e+300"), std::string::npos) << huge.out;

  // A compact file whose header says it came from 10^12 points.
  std::string bytes = testing::ReadFileBytes(compact);
  const std::string recorded = "original_points 20000";
  ASSERT_NE(bytes.find(recorded), std::string::npos);
  bytes.replace(bytes.find(recorded), recorded.size(), "original_points 1000000000000");
  const std::string claims = dir.File("claims.ply");
  testing::WriteFile(claims, bytes);
  CommandRun rate = PcmWithin(3, "refine " + claims + " " + out + " --rate 1");
  EXPECT_EQ(rate.exit_code, 1) << rate.out;
  EXPECT_NE(rate.out.find("rate 1 × 1000000000000 original points asks for 1e+12 points"),
            std::string::npos)
      << rate.out;

  // More than the disk holds: 25 B a refined point in the output, and as much again in the last
  // round's files when the work dir is on the same file system.
  const uint64_t free_bytes = std::filesystem::space(dir.path()).available;
  if (free_bytes / 50 < kMaxCloudPoints) {
    CommandRun full =
        PcmWithin(3, "refine " + compact + " " + out + " --target-points " +
                         std::to_string(kMaxCloudPoints) + " --work-dir " + dir.path().string());
    EXPECT_EQ(full.exit_code, 1) << full.out;
    EXPECT_NE(full.out.find("RESOURCE_EXHAUSTED"), std::string::npos) << full.out;
    EXPECT_NE(full.out.find("the output of 4000000000 points"), std::string::npos) << full.out;
    EXPECT_NE(full.out.find("free on its file system"), std::string::npos) << full.out;
  } else {
    std::cout << "(the disk-space refusal of refine is not tried: " << free_bytes
              << " bytes free)\n";
  }
  if (free_bytes / 24 < kMaxCloudPoints - 1'000'000) {
    const uint64_t points = free_bytes / 24 + 1'000'000;
    CommandRun full = PcmWithin(3, "sample " + testing::DataPath("fandisk.off") + " " + out +
                                       " --points " + std::to_string(points));
    EXPECT_EQ(full.exit_code, 1) << full.out;
    EXPECT_NE(full.out.find(out + ": " + std::to_string(points) + " points: at least"),
              std::string::npos)
        << full.out;
  } else {
    std::cout << "(the disk-space refusal of sample is not tried: " << free_bytes
              << " bytes free)\n";
  }
  EXPECT_TRUE(NamesWith(dir.path(), "dense").empty()) << "something was written";
}

// SIGINT, SIGTERM and SIGHUP stop a job: its temporary output goes, and pcm exits 128 + the
// signal.
TEST(CliTest, ASignalStopsTheJobRemovesItsOutputAndExitsWithItsCode) {
  testing::ScratchDir dir;
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    // 50 M points: about 10 s of writing, stopped as soon as the output is begun.
    const pid_t pid = StartPcm(
        {"sample", testing::DataPath("fandisk.off"), dir.File("big.ply"), "--points", "50000000"},
        dir.File("log"));
    EXPECT_TRUE(WaitUntil([&] { return !NamesWith(dir.path(), "big.ply.tmp-").empty(); }, 2))
        << "the output was never begun";
    const auto sent = std::chrono::steady_clock::now();
    kill(pid, signal);
    EXPECT_EQ(WaitFor(pid), 128 + signal) << testing::ReadFileBytes(dir.File("log"));
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count(), 1);
    EXPECT_NE(testing::ReadFileBytes(dir.File("log")).find("stopped by SIG"), std::string::npos)
        << testing::ReadFileBytes(dir.File("log"));
    EXPECT_TRUE(NamesWith(dir.path(), "big.ply").empty()) << signal << ": output left";
  }
}

// A refine job in tiles, stopped by SIGTERM: its work directory and temporary output go too.
TEST(CliTest, SigtermStopsARefineInTilesAndRemovesItsWorkDirectory) {
  testing::ScratchDir dir;
  const std::string compact = CompactFandisk(dir);
  const std::filesystem::path work = dir.path() / "work";
  std::filesystem::create_directories(work);
  // 4 M output points under 64 MiB: a few seconds of rounds in tiles under `work`.
  const pid_t pid = StartPcm({"refine", compact, dir.File("dense.ply"), "--factor", "2000",
                              "--memory-limit", "64M", "--work-dir", work.string()},
                             dir.File("log"));
  EXPECT_TRUE(WaitUntil(
      [&] {
        const std::vector<std::string> jobs = NamesWith(work, "pcm-");
        std::error_code error;
        return !jobs.empty() && !std::filesystem::is_empty(work / jobs[0], error) && !error;
      },
      2))
      << "the job never made its files";
  kill(pid, SIGTERM);
  EXPECT_EQ(WaitFor(pid), 143) << testing::ReadFileBytes(dir.File("log"));
  EXPECT_TRUE(NamesWith(work, "").empty()) << "the work directory was left";
  EXPECT_TRUE(NamesWith(dir.path(), "dense.ply").empty()) << "output left";
}

}  // namespace
}  // namespace pcm
