#include "tests/soak/serve_child.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <fmt/format.h>

extern char** environ;

namespace pcm::soak {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point After(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

Status ErrnoError(const std::string& what) {
  return {StatusCodeForErrno(errno), fmt::format("{}: {}", what, std::strerror(errno))};
}

// Closes the descriptors it holds unless released.
struct DescriptorGuard {
  std::vector<int> fds;
  ~DescriptorGuard() {
    for (int fd : fds) close(fd);
  }
};

}  // namespace

Result<std::unique_ptr<ServeChild>> ServeChild::Start(const std::string& binary,
                                                      const std::vector<std::string>& flags,
                                                      const std::string& log_file, double seconds) {
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) return ErrnoError("pipe2");
  DescriptorGuard guard{{out[0], out[1]}};
  const int log = open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) return ErrnoError(log_file);
  guard.fds.push_back(log);

  std::vector<std::string> args = {binary, "serve", "--listen", "127.0.0.1:0"};
  args.insert(args.end(), flags.begin(), flags.end());
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log, STDERR_FILENO);
  // The soak run blocks its stop signals in every thread (client/stop_signals.h); the server
  // must still take SIGTERM.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int spawned =
      posix_spawn(&pid, binary.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    return UnavailableError(fmt::format("cannot run {}: {}", binary, std::strerror(spawned)));
  }
  guard.fds = {out[1], log};  // the read end now belongs to the child object
  std::unique_ptr<ServeChild> child(new ServeChild(pid, out[0]));
  PCM_RETURN_IF_ERROR(child->ReadAddress(seconds, log_file));
  return child;
}

Status ServeChild::ReadAddress(double seconds, const std::string& log_file) {
  const std::string prefix = "pcm serve: listening on ";
  const auto deadline = After(seconds);
  std::string line;
  while (line.find('\n') == std::string::npos) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    pollfd ready{stdout_fd_, POLLIN, 0};
    if (left.count() <= 0 || poll(&ready, 1, static_cast<int>(left.count())) <= 0) {
      return UnavailableError(
          fmt::format("pcm serve printed no address within {} s (its log: {})", seconds, log_file));
    }
    char buffer[256];
    const ssize_t n = read(stdout_fd_, buffer, sizeof buffer);
    if (n <= 0) {
      return UnavailableError(
          fmt::format("pcm serve exited before listening (its log: {})", log_file));
    }
    line.append(buffer, static_cast<size_t>(n));
  }
  line.resize(line.find('\n'));
  if (line.rfind(prefix, 0) != 0) {
    return UnavailableError(fmt::format("pcm serve printed '{}', not its address", line));
  }
  address_ = line.substr(prefix.size());
  return Status::Ok();
}

ServeChild::~ServeChild() {
  if (!reaped_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  close(stdout_fd_);
}

Result<uint64_t> ServeChild::StatusBytes(const std::string& field) const {
  const std::string path = fmt::format("/proc/{}/status", pid_);
  std::ifstream status(path);
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) {
      return std::strtoull(line.c_str() + field.size() + 1, nullptr, 10) * 1024;  // in kB
    }
  }
  return NotFoundError(fmt::format("{}: no {} line (has the server exited?)", path, field));
}

Result<uint64_t> ServeChild::ResidentBytes() const { return StatusBytes("VmRSS"); }

Result<uint64_t> ServeChild::PeakResidentBytes() {
  PCM_ASSIGN_OR_RETURN(const uint64_t peak, StatusBytes("VmHWM"));
  const std::string path = fmt::format("/proc/{}/clear_refs", pid_);
  std::ofstream clear_refs(path);
  clear_refs << "5";
  clear_refs.close();
  if (!clear_refs) return PermissionDeniedError(path + ": cannot reset the peak (VmHWM)");
  return peak;
}

Result<size_t> ServeChild::OpenDescriptors() const {
  const std::filesystem::path dir = fmt::format("/proc/{}/fd", pid_);
  std::error_code error;
  size_t count = 0;
  for (auto it = std::filesystem::directory_iterator(dir, error);
       !error && it != std::filesystem::directory_iterator(); it.increment(error)) {
    ++count;
  }
  if (error) return NotFoundError(fmt::format("{}: {}", dir.string(), error.message()));
  return count;
}

Result<int> ServeChild::Terminate(double seconds) {
  if (reaped_) return FailedPreconditionError("pcm serve was already reaped");
  kill(pid_, SIGTERM);
  const auto deadline = After(seconds);
  while (Clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      reaped_ = true;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return Status(StatusCode::kDeadlineExceeded,
                fmt::format("pcm serve (pid {}) still ran {} s after SIGTERM", pid_, seconds));
}

}  // namespace pcm::soak
