// `pcm simplify` and `pcm refine` with --memory-limit and --work-dir (client/engine_flags.h), run
// as a user runs them: the peak memory of a tiled run, its output against one tile's, and the
// job directories left behind (none) when a run succeeds, fails or is killed.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io/point_file.h"
#include "core/pipeline/engine.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

namespace fs = std::filesystem;
constexpr uint64_t kMiB = uint64_t{1} << 20;

// `pcm ARGS...` as a child process, its stdout and stderr each in a file of `dir`.
class PcmProcess {
 public:
  PcmProcess(const testing::ScratchDir& dir, const std::vector<std::string>& args)
      : out_path_(dir.File("stdout-" + std::to_string(++runs_))),
        err_path_(dir.File("stderr-" + std::to_string(runs_))) {
    std::vector<std::string> all = {PCM_BINARY};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out, STDOUT_FILENO);
      dup2(err, STDERR_FILENO);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out);
    close(err);
  }
  ~PcmProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  pid_t pid() const { return pid_; }
  void Kill() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    reaped_ = true;
  }
  // Waits for the child: its exit code (-1 when killed by a signal), and its peak resident set.
  int Wait() {
    int status = 0;
    rusage usage{};
    wait4(pid_, &status, 0, &usage);
    reaped_ = true;
    peak_rss_bytes_ = static_cast<uint64_t>(usage.ru_maxrss) * 1024;  // ru_maxrss is in KiB
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  uint64_t peak_rss_bytes() const { return peak_rss_bytes_; }
  std::string out() const { return testing::ReadFileBytes(out_path_); }
  std::string err() const { return testing::ReadFileBytes(err_path_); }

 private:
  static inline int runs_ = 0;
  std::string out_path_, err_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  uint64_t peak_rss_bytes_ = 0;
};

struct Outcome {
  int exit_code = -1;
  std::string out, err;
  uint64_t peak_rss_bytes = 0;
};

Outcome Pcm(const testing::ScratchDir& dir, const std::vector<std::string>& args) {
  PcmProcess process(dir, args);
  Outcome run;
  run.exit_code = process.Wait();
  run.out = process.out();
  run.err = process.err();
  run.peak_rss_bytes = process.peak_rss_bytes();
  return run;
}

// The "pcm-*" entries of `dir` (the engine's job directories).
std::vector<std::string> JobDirs(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ignored;
  for (const auto& entry : fs::directory_iterator(dir, ignored)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("pcm-", 0) == 0) names.push_back(name);
  }
  return names;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += n + " ";
  return text;
}

// Bunny samples shared by the tests (seed 7): 3 M points, which 96 MiB cuts into tiles, and
// 1 M, which 64 MiB does.
class EngineFlagsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = std::make_unique<testing::ScratchDir>();
    for (const auto& [count, path] : {std::pair{3'000'000, &large_}, {1'000'000, &medium_}}) {
      testing::SampledModel model = testing::SampleModel("bunny.off", count, 7);
      *path = data_->File("bunny-" + std::to_string(count) + ".ply");
      const Status written = WritePlyFile(*path, model.samples.points);
      ASSERT_TRUE(written.ok()) << written.ToString();
    }
  }
  static void TearDownTestSuite() { data_.reset(); }

  static inline std::unique_ptr<testing::ScratchDir> data_;
  static inline std::string large_, medium_;
  testing::ScratchDir dir_;
};

TEST_F(EngineFlagsTest, PeakMemoryStaysWithinTheLimitAndTilesDoNotChangeTheOutput) {
  const fs::path work = dir_.path() / "work";
  fs::create_directories(work);
  const std::string tiled = dir_.File("tiled.ply"), whole = dir_.File("whole.ply");
  Outcome small = Pcm(dir_, {"simplify", large_, tiled, "--rate", "0.1", "--memory-limit", "96M",
                             "--work-dir", work.string(), "--json"});
  ASSERT_EQ(small.exit_code, 0) << small.err;
  Outcome large = Pcm(dir_, {"simplify", large_, whole, "--rate", "0.1", "--memory-limit", "4G",
                             "--work-dir", work.string(), "--json"});
  ASSERT_EQ(large.exit_code, 0) << large.err;
  std::cout << "peak RSS of 3 M points at --memory-limit 96M: " << small.peak_rss_bytes / kMiB
            << " MiB; at 4G: " << large.peak_rss_bytes / kMiB << " MiB\n";
  RecordProperty("peak_rss_96M_bytes", std::to_string(small.peak_rss_bytes));
  RecordProperty("peak_rss_4G_bytes", std::to_string(large.peak_rss_bytes));

  const auto tiled_summary = nlohmann::json::parse(small.out);
  const auto whole_summary = nlohmann::json::parse(large.out);
  EXPECT_EQ(tiled_summary["input_points"], 3'000'000);
  EXPECT_EQ(tiled_summary["output_points"], 300'000);
  EXPECT_GT(tiled_summary["tiles"].get<uint64_t>(), 1u) << small.out;
  EXPECT_GT(tiled_summary["peak_disk_bytes"].get<uint64_t>(), 12u * 3'000'000) << small.out;
  EXPECT_GT(tiled_summary["seconds"]["first_output"].get<double>(), 0.0) << small.out;
  EXPECT_EQ(whole_summary["tiles"], 1) << large.out;
  EXPECT_EQ(whole_summary["peak_disk_bytes"], 0) << large.out;
  // 96 MiB for the job, 64 MiB for what any process holds (code, libraries, TBB's threads).
  EXPECT_LT(small.peak_rss_bytes, (96 + 64) * kMiB);

  const std::string tiled_bytes = testing::ReadFileBytes(tiled);
  ASSERT_FALSE(tiled_bytes.empty());
  EXPECT_TRUE(tiled_bytes == testing::ReadFileBytes(whole)) << "tiling changed the output";
  EXPECT_TRUE(JobDirs(work).empty()) << Joined(JobDirs(work));
}

TEST_F(EngineFlagsTest, TheSummaryNamesTilesAndPeakDiskWhenThereAreSeveral) {
  Outcome tiled = Pcm(dir_, {"simplify", medium_, dir_.File("out.ply"), "--rate", "0.05",
                             "--memory-limit", "64M", "--work-dir", dir_.path().string()});
  ASSERT_EQ(tiled.exit_code, 0) << tiled.err;
  EXPECT_NE(tiled.out.find("  tiles          "), std::string::npos) << tiled.out;
  EXPECT_NE(tiled.out.find("peak disk"), std::string::npos) << tiled.out;
  Outcome whole = Pcm(dir_, {"simplify", testing::DataPath("kitten.xyz"), dir_.File("kitten.ply")});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(whole.out.find("tiles"), std::string::npos) << whole.out;
  EXPECT_TRUE(JobDirs(dir_.path()).empty()) << Joined(JobDirs(dir_.path()));
}

TEST_F(EngineFlagsTest, FailedRunsLeaveNothingInTheWorkDir) {
  const fs::path work = dir_.path() / "work";
  fs::create_directories(work);
  // The output's directory is missing: found before the job starts, so no tiles are written.
  const std::string nowhere = (dir_.path() / "missing" / "out.ply").string();
  Outcome no_dir = Pcm(
      dir_, {"simplify", medium_, nowhere, "--memory-limit", "64M", "--work-dir", work.string()});
  EXPECT_EQ(no_dir.exit_code, 1);
  EXPECT_NE(no_dir.err.find(nowhere), std::string::npos) << no_dir.err;
  EXPECT_TRUE(JobDirs(work).empty()) << Joined(JobDirs(work));

  // The input stops in the middle of its body, after some of it was spilled.
  const std::string truncated = dir_.File("truncated.ply");
  const std::string bytes = testing::ReadFileBytes(medium_);
  testing::WriteFile(truncated, bytes.substr(0, bytes.size() * 2 / 3));
  Outcome cut = Pcm(dir_, {"simplify", truncated, dir_.File("out.ply"), "--memory-limit", "64M",
                           "--work-dir", work.string()});
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_NE(cut.err.find("truncated.ply"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("truncated: the file ends after"), std::string::npos) << cut.err;
  EXPECT_FALSE(fs::exists(dir_.File("out.ply")));
  EXPECT_TRUE(JobDirs(work).empty()) << Joined(JobDirs(work));
}

TEST_F(EngineFlagsTest, AKilledRunsDirectoryIsSweptByTheNextRunAndALiveOnesIsNot) {
  const fs::path work = dir_.path() / "work";
  fs::create_directories(work);
  const std::string prefix = "pcm-";
  PcmProcess killed(dir_, {"simplify", medium_, dir_.File("never.ply"), "--memory-limit", "64M",
                           "--threads", "1", "--work-dir", work.string()});
  const std::string own = prefix + HostTag() + "-" + std::to_string(killed.pid()) + "-";
  // Wait for its job directory, and for tiles in it.
  fs::path stale;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const std::string& name : JobDirs(work)) {
      std::error_code error;
      if (name.rfind(own, 0) == 0 && !fs::is_empty(work / name, error) && !error) {
        stale = work / name;
      }
    }
    if (!stale.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(stale.empty()) << "the run never made its job directory in " << work;
  killed.Kill();
  ASSERT_TRUE(fs::exists(stale)) << "a killed run cannot have removed its directory";

  // A directory named after a live process (this one) is not a leftover, nor is one of another
  // host (a replica sharing the directory), whatever its pid; a gone pid of this host is.
  const fs::path live = work / (prefix + HostTag() + "-" + std::to_string(getpid()) + "-abcdef");
  fs::create_directories(live);
  testing::WriteFile((live / "tile-0").string(), "in use");
  constexpr const char* kNoSuchPid = "2147483647";  // above any pid_max
  const fs::path other_host = work / (prefix + "other.host-" + kNoSuchPid + "-abcdef");
  fs::create_directories(other_host);
  const fs::path gone = work / (prefix + HostTag() + "-" + kNoSuchPid + "-abcdef");
  fs::create_directories(gone);
  Outcome next = Pcm(dir_, {"simplify", testing::DataPath("kitten.xyz"), dir_.File("kitten.ply"),
                            "--work-dir", work.string()});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_FALSE(fs::exists(stale)) << stale << " was not swept";
  EXPECT_TRUE(fs::exists(live / "tile-0")) << "a live process's directory was swept";
  EXPECT_FALSE(fs::exists(gone)) << gone << " was not swept";
  EXPECT_TRUE(fs::exists(other_host)) << "another host's directory was swept";
  std::vector<std::string> left = {live.filename().string(), other_host.filename().string()};
  std::sort(left.begin(), left.end());
  std::vector<std::string> dirs = JobDirs(work);
  std::sort(dirs.begin(), dirs.end());
  EXPECT_EQ(dirs, left);
}

TEST_F(EngineFlagsTest, AWorkDirThatCannotBeUsedIsNamed) {
  Outcome run = Pcm(dir_, {"simplify", testing::DataPath("kitten.xyz"), dir_.File("out.ply"),
                           "--work-dir", "/nonexistent/x"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("/nonexistent/x"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_.File("out.ply")));
}

TEST_F(EngineFlagsTest, BadValuesAndServerRunsAreRefused) {
  const std::string in = testing::DataPath("kitten.xyz"), out = dir_.File("out.ply");
  for (const std::string& value : std::vector<std::string>{"12Q", "lots", "-5M", "99999999999T"}) {
    Outcome run = Pcm(dir_, {"simplify", in, out, "--memory-limit=" + value});
    EXPECT_NE(run.exit_code, 0) << value;
    EXPECT_NE(run.err.find("--memory-limit"), std::string::npos) << value << ": " << run.err;
    EXPECT_NE(run.err.find(value), std::string::npos) << value << ": " << run.err;
  }
  Outcome below = Pcm(dir_, {"refine", in, out, "--factor", "2", "--memory-limit", "32M"});
  EXPECT_NE(below.exit_code, 0);
  EXPECT_NE(below.err.find("--memory-limit"), std::string::npos) << below.err;
  EXPECT_NE(below.err.find("64 MiB"), std::string::npos) << below.err;

  // Remote runs use the server's limits; no connection is tried (port 1).
  for (const std::string command : {"simplify", "refine"}) {
    for (const std::vector<std::string>& flag :
         {std::vector<std::string>{"--memory-limit", "96M"}, {"--work-dir", "/tmp"}}) {
      std::vector<std::string> args = {command, in, out, "--server", "127.0.0.1:1"};
      args.insert(args.end(), flag.begin(), flag.end());
      Outcome run = Pcm(dir_, args);
      EXPECT_EQ(run.exit_code, 2) << command << " " << flag[0];  // a usage error
      EXPECT_NE(run.err.find(flag[0] + " applies to a job run in process"), std::string::npos)
          << run.err;
      EXPECT_NE(run.err.find("pcm-net serve --memory-limit"), std::string::npos) << run.err;
    }
  }
  EXPECT_FALSE(fs::exists(out));
}

// The compact bunny (1 M points simplified at 10 %) refined to 3 M points: 264 MiB in memory, so
// 96 MiB refines it round by round in tiles, with the same bytes.
TEST_F(EngineFlagsTest, RefineInTilesStaysWithinTheLimitWithTheSameOutput) {
  const fs::path work = dir_.path() / "work";
  fs::create_directories(work);
  const std::string compact = dir_.File("compact.ply");
  ASSERT_EQ(Pcm(dir_, {"simplify", medium_, compact, "--rate", "0.1"}).exit_code, 0);
  const std::string tiled = dir_.File("tiled.ply"), whole = dir_.File("whole.ply");
  Outcome small = Pcm(dir_, {"refine", compact, tiled, "--target-points", "3000000",
                             "--memory-limit", "96M", "--work-dir", work.string(), "--json"});
  ASSERT_EQ(small.exit_code, 0) << small.err;
  Outcome large = Pcm(dir_, {"refine", compact, whole, "--target-points", "3000000",
                             "--memory-limit", "4G", "--work-dir", work.string(), "--json"});
  ASSERT_EQ(large.exit_code, 0) << large.err;
  std::cout << "peak RSS of refining to 3 M points at --memory-limit 96M: "
            << small.peak_rss_bytes / kMiB << " MiB; at 4G: " << large.peak_rss_bytes / kMiB
            << " MiB\n";
  const auto tiled_summary = nlohmann::json::parse(small.out);
  EXPECT_EQ(tiled_summary["output_points"], 3'000'000);
  EXPECT_GT(tiled_summary["tiles"].get<uint64_t>(), 1u) << small.out;
  EXPECT_GT(tiled_summary["peak_disk_bytes"].get<uint64_t>(), 25u * 3'000'000) << small.out;
  EXPECT_EQ(nlohmann::json::parse(large.out)["tiles"], 1) << large.out;
  EXPECT_LT(small.peak_rss_bytes, (96 + 64) * kMiB);
  EXPECT_GT(large.peak_rss_bytes, small.peak_rss_bytes) << "the limit made a difference";
  const std::string tiled_bytes = testing::ReadFileBytes(tiled);
  ASSERT_FALSE(tiled_bytes.empty());
  EXPECT_TRUE(tiled_bytes == testing::ReadFileBytes(whole)) << "tiling changed the output";
  EXPECT_TRUE(JobDirs(work).empty()) << Joined(JobDirs(work));
}

}  // namespace
}  // namespace pcm
