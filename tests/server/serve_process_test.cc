// `pcm serve` as a child process: SIGTERM during a job exits cleanly (code 0) with nothing left
// in the work dir, whether the job is cancelled after the drain timeout or finishes within it.
// With a small --memory-limit, jobs go through tiles in their work dir: the same bytes as a local
// run, nothing left after a full disk, and a killed server's files swept by the next one.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
#include "core/pipeline/engine.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

// How ServeProcess runs the child besides its flags.
struct ServeEnvironment {
  std::string log_file;          // its stderr (the job log lines); empty: the test's stderr
  uint64_t file_size_limit = 0;  // RLIMIT_FSIZE, SIGXFSZ ignored: writes past it fail (EFBIG)
};

class ServeProcess {
 public:
  // Starts `pcm serve --listen 127.0.0.1:0 --work-dir <work> <extra...>` and reads its address
  // (empty when it exits without listening).
  ServeProcess(const std::string& work_dir, const std::vector<std::string>& extra,
               const ServeEnvironment& environment = {}) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    const int log = environment.log_file.empty()
                        ? -1
                        : open(environment.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      if (log >= 0) dup2(log, STDERR_FILENO);
      close(out[0]);
      close(out[1]);
      if (environment.file_size_limit > 0) {
        signal(SIGXFSZ, SIG_IGN);
        const rlimit limit{environment.file_size_limit, environment.file_size_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
      }
      std::vector<std::string> args = {PCM_BINARY,    "serve",      "--listen",
                                       "127.0.0.1:0", "--work-dir", work_dir};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    if (log >= 0) close(log);
    FILE* child_stdout = fdopen(out[0], "r");
    char line[256] = {};
    if (std::fgets(line, sizeof line, child_stdout) != nullptr) {
      const std::string text = line;
      const std::string prefix = "pcm serve: listening on ";
      if (text.rfind(prefix, 0) == 0)
        address_ = text.substr(prefix.size(), text.size() - prefix.size() - 1);
    }
    std::fclose(child_stdout);
  }
  ~ServeProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  const std::string& address() const { return address_; }
  void Signal(int signal) const { kill(pid_, signal); }

  // Waits up to `seconds` for the child; its exit code, or -1 (still running or killed).
  int Wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::string address_;
};

size_t Entries(const std::filesystem::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

bool WaitForEntries(const std::filesystem::path& dir, size_t n, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::filesystem::exists(dir) && Entries(dir) == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(ServeProcessTest, SigtermCancelsAStalledJobAfterTheDrainTimeoutAndExitsCleanly) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  // Left by an earlier process of this host (its pid is above any pid_max): swept.
  std::filesystem::create_directories(work / ("job-" + HostTag() + "-2147483647-1"));
  ServeProcess serve(work.string(), {"--drain-timeout", "0.5"});
  ASSERT_FALSE(serve.address().empty()) << "pcm serve did not print its address";
  ASSERT_TRUE(WaitForEntries(work, 0, 2.0)) << "the stale job dir was not swept";

  auto channel = grpc::CreateChannel(serve.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext context;
  auto stream = stub->Simplify(&context);
  std::vector<Vec3f> points(1'000, Vec3f(1, 2, 3));
  ASSERT_TRUE(stream->Write(HeaderRequest(2'000)));
  ASSERT_TRUE(stream->Write(ChunkRequest(points)));  // then the client stalls
  ASSERT_TRUE(WaitForEntries(work, 1, 5.0)) << "the job never made its work dir";

  const auto signalled = std::chrono::steady_clock::now();
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(10.0), 0) << "pcm serve did not exit with 0 after SIGTERM";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  EXPECT_GE(seconds, 0.4) << "the drain timeout was not waited for";
  EXPECT_LT(seconds, 5.0);
  EXPECT_EQ(Entries(work), 0u) << "files left in the work dir";
  v1::JobResponse response;
  while (stream->Read(&response)) {
  }
  const grpc::StatusCode code = stream->Finish().error_code();
  EXPECT_TRUE(code == grpc::StatusCode::CANCELLED || code == grpc::StatusCode::UNAVAILABLE) << code;
}

TEST(ServeProcessTest, SigtermLetsARunningJobFinishWithinTheDrainTimeout) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  // Large enough that the job is still running when its work dir is seen (a 150 k job can
  // come and go between two looks).
  SampledModel model = SampleModel("bunny.off", 600'000, 3);
  const std::string input = dir.File("bunny.ply");
  ASSERT_TRUE(WritePlyFile(input, model.samples.points).ok());
  ServeProcess serve(work.string(), {"--drain-timeout", "20", "--threads", "1"});
  ASSERT_FALSE(serve.address().empty());

  client::RemoteOptions remote;
  remote.server = serve.address();
  auto job = std::async(std::launch::async, [&] {
    return SimplifyRemotely(remote, input, dir.File("out.ply"), {.rate = 0.1});
  });
  ASSERT_TRUE(WaitForEntries(work, 1, 5.0)) << "the job never made its work dir";
  serve.Signal(SIGTERM);
  auto result = job.get();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.stats.output_points, 60'000u);
  EXPECT_EQ(serve.Wait(10.0), 0);
  EXPECT_EQ(Entries(work), 0u);

  // And local equals remote here too.
  ASSERT_TRUE(SimplifyLocally(input, dir.File("local.ply"), {.rate = 0.1}).ok());
  EXPECT_TRUE(ReadFileBytes(dir.File("local.ply")) == ReadFileBytes(dir.File("out.ply")));
}

// The "job-*" directories of `work` holding an engine directory ("pcm-*") with files in it.
std::vector<std::filesystem::path> TiledJobDirs(const std::filesystem::path& work) {
  std::vector<std::filesystem::path> found;
  std::error_code error;
  for (const auto& job : std::filesystem::directory_iterator(work, error)) {
    for (const auto& inner : std::filesystem::directory_iterator(job.path(), error)) {
      const bool engine = inner.path().filename().string().rfind("pcm-", 0) == 0;
      if (engine && !std::filesystem::is_empty(inner.path(), error) && !error) {
        found.push_back(job.path());
      }
    }
  }
  return found;
}

// A bunny of 1 M points (seed 7), which a job's 64 MiB cuts into tiles, shared by the tests.
const std::string& MillionPointBunny() {
  static const ScratchDir dir;  // removed at exit
  static const std::string path = WriteSampledModel(dir, "bunny.off", 1'000'000, "bunny.ply");
  return path;
}

// 128 MiB over 2 jobs: 64 MiB a job, the least the engine takes; a 1 M point cloud needs tiles.
const std::vector<std::string> kSmallMemory = {"--memory-limit", "128M", "--max-jobs", "2"};

TEST(ServeProcessTest, ATiledJobGivesTheBytesOfTheLocalRun) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  const std::string log = dir.File("serve.log");
  ServeProcess serve(work.string(), kSmallMemory, {.log_file = log});
  ASSERT_FALSE(serve.address().empty()) << ReadFileBytes(log);
  client::RemoteOptions remote;
  remote.server = serve.address();
  const std::string& input = MillionPointBunny();
  auto result = SimplifyRemotely(remote, input, dir.File("remote.ply"), {.rate = 0.1});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.stats.output_points, 100'000u);
  ASSERT_TRUE(SimplifyLocally(input, dir.File("local.ply"), {.rate = 0.1}).ok());  // one tile
  const std::string local = ReadFileBytes(dir.File("local.ply"));
  ASSERT_FALSE(local.empty());
  EXPECT_TRUE(local == ReadFileBytes(dir.File("remote.ply"))) << "the tiled job's output differs";
  EXPECT_TRUE(WaitForEntries(work, 0, 2.0)) << "the job left files in the work dir";
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(10.0), 0);
  // The job's log line says it was tiled (the wire's summary does not carry it).
  const std::string logged = ReadFileBytes(log);
  EXPECT_NE(logged.find("1000000 points in, 100000 out, "), std::string::npos) << logged;
  EXPECT_NE(logged.find(" tiles, peak disk "), std::string::npos) << logged;
  EXPECT_NE(logged.find("max 2 jobs of 64 MiB memory"), std::string::npos) << logged;
}

// Refining the compact bunny to 3 M points needs 264 MiB whole: a job's 64 MiB refines it in
// tiles, round by round, with the bytes of the local run (in memory).
TEST(ServeProcessTest, ATiledRefineJobGivesTheBytesOfTheLocalRun) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  const std::string log = dir.File("serve.log");
  const std::string compact = dir.File("compact.ply");
  ASSERT_TRUE(SimplifyLocally(MillionPointBunny(), compact, {.rate = 0.1}).ok());
  ServeProcess serve(work.string(), kSmallMemory, {.log_file = log});
  ASSERT_FALSE(serve.address().empty()) << ReadFileBytes(log);
  client::RemoteOptions remote;
  remote.server = serve.address();
  RefineOptions options;
  options.target_points = 3'000'000;
  auto result = RefineRemotely(remote, compact, dir.File("remote.ply"), options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->summary.stats.output_points, 3'000'000u);
  EXPECT_GT(result->summary.tiles, 1u);
  ASSERT_TRUE(RefineLocally(compact, dir.File("local.ply"), options).ok());
  const std::string local = ReadFileBytes(dir.File("local.ply"));
  ASSERT_FALSE(local.empty());
  EXPECT_TRUE(local == ReadFileBytes(dir.File("remote.ply"))) << "the tiled job's output differs";
  EXPECT_TRUE(WaitForEntries(work, 0, 2.0)) << "the job left files in the work dir";
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(10.0), 0);
  EXPECT_NE(ReadFileBytes(log).find(" tiles, peak disk "), std::string::npos) << ReadFileBytes(log);
}

TEST(ServeProcessTest, AMemoryLimitTooSmallForMaxJobsIsRefusedAtStart) {
  ScratchDir dir;
  const std::string log = dir.File("serve.log");
  ServeProcess serve((dir.path() / "work").string(), {"--memory-limit", "128M", "--max-jobs", "4"},
                     {.log_file = log});
  EXPECT_TRUE(serve.address().empty());
  EXPECT_EQ(serve.Wait(10.0), 1);
  const std::string logged = ReadFileBytes(log);
  EXPECT_NE(logged.find("--memory-limit 128 MiB over --max-jobs 4 leaves each job 32 MiB"),
            std::string::npos)
      << logged;
  EXPECT_NE(logged.find("64 MiB"), std::string::npos) << logged;

  ServeProcess bad((dir.path() / "work").string(), {"--memory-limit", "2X"}, {.log_file = log});
  EXPECT_TRUE(bad.address().empty());
  EXPECT_NE(bad.Wait(10.0), 0);
  EXPECT_NE(ReadFileBytes(log).find("--memory-limit: size '2X'"), std::string::npos)
      << ReadFileBytes(log);
}

TEST(ServeProcessTest, ANewServerSweepsTheTilesOfAKilledOne) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  std::vector<std::string> flags = kSmallMemory;
  flags.insert(flags.end(), {"--threads", "1"});
  auto killed = std::make_unique<ServeProcess>(work.string(), flags);
  ASSERT_FALSE(killed->address().empty());
  client::RemoteOptions remote;
  remote.server = killed->address();
  auto job = std::async(std::launch::async, [&] {
    return SimplifyRemotely(remote, MillionPointBunny(), dir.File("out.ply"), {.rate = 0.1});
  });
  std::vector<std::filesystem::path> tiled;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (tiled.empty() && std::chrono::steady_clock::now() < deadline) {
    tiled = TiledJobDirs(work);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(tiled.size(), 1u) << "the job never wrote tiles in its work dir";
  killed->Signal(SIGKILL);
  EXPECT_EQ(killed->Wait(10.0), -1);
  EXPECT_FALSE(job.get().ok()) << "the job cannot have finished on a killed server";
  ASSERT_TRUE(std::filesystem::exists(tiled[0])) << "nothing left to sweep";

  // A replica on another host sharing the work dir: its job is not this server's to sweep.
  const std::filesystem::path replica = work / "job-other.host-2147483647-1";
  std::filesystem::create_directories(replica);
  ServeProcess next(work.string(), kSmallMemory);
  ASSERT_FALSE(next.address().empty());
  EXPECT_FALSE(std::filesystem::exists(tiled[0])) << tiled[0] << " was not swept at start";
  EXPECT_TRUE(std::filesystem::exists(replica)) << "another host's job was swept";
  EXPECT_EQ(Entries(work), 1u);
}

TEST(ServeProcessTest, AJobThatRunsOutOfDiskFailsAndTheServerServesTheNext) {
  ScratchDir dir;
  const std::filesystem::path work = dir.path() / "work";
  // Files of the server process stop at 4 MiB: the 1 M point spill (12 MB) cannot be written.
  ServeProcess serve(work.string(), kSmallMemory,
                     {.log_file = dir.File("serve.log"), .file_size_limit = 4 << 20});
  ASSERT_FALSE(serve.address().empty()) << ReadFileBytes(dir.File("serve.log"));
  client::RemoteOptions remote;
  remote.server = serve.address();
  auto full = SimplifyRemotely(remote, MillionPointBunny(), dir.File("full.ply"), {.rate = 0.1});
  EXPECT_EQ(full.status().code(), StatusCode::kResourceExhausted) << full.status().ToString();
  EXPECT_NE(full.status().message().find(work.string()), std::string::npos)
      << full.status().ToString();
  EXPECT_FALSE(std::filesystem::exists(dir.File("full.ply")));
  EXPECT_TRUE(WaitForEntries(work, 0, 2.0)) << "the failed job left files in the work dir";

  const std::string kitten = DataPath("kitten.xyz");
  auto next = SimplifyRemotely(remote, kitten, dir.File("remote.ply"), {.rate = 0.2});
  ASSERT_TRUE(next.ok()) << next.status().ToString();
  ASSERT_TRUE(SimplifyLocally(kitten, dir.File("local.ply"), {.rate = 0.2}).ok());
  EXPECT_TRUE(ReadFileBytes(dir.File("local.ply")) == ReadFileBytes(dir.File("remote.ply")));
}

}  // namespace
}  // namespace pcm::testing
