// `pcm serve` as a child process: SIGTERM during a job exits cleanly (code 0) with nothing left
// in the work dir, whether the job is cancelled after the drain timeout or finishes within it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

class ServeProcess {
 public:
  // Starts `pcm serve --listen 127.0.0.1:0 --work-dir <work> <extra...>` and reads its address.
  ServeProcess(const std::string& work_dir, const std::vector<std::string>& extra) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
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
  std::filesystem::create_directories(work / "job-7-1");  // left by an earlier process: swept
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

}  // namespace
}  // namespace pcm::testing
