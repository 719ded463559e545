// pcm_soak: one `pcm serve`, many concurrent clients for N minutes (good jobs checked byte for
// byte against local runs, malformed streams, cancels, deadlines, stalled clients), then a report
// of what the clients saw and what the server kept: its memory, its descriptors, its files.
// Exits 0 when every target is met, 1 when one is missed, 2 for a command line that cannot run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "client/stop_signals.h"
#include "tests/soak/good_jobs.h"
#include "tests/soak/hostile_calls.h"
#include "tests/soak/serve_child.h"
#include "tests/soak/server_monitor.h"
#include "tests/soak/soak_clients.h"
#include "tests/soak/soak_report.h"
#include "tests/support/test_support.h"

namespace pcm::soak {
namespace {

using Clock = std::chrono::steady_clock;

// The command line; main() says what each flag means.
struct SoakFlags {
  double minutes = 30;
  int clients = 8;
  uint64_t seed = 1;
  int max_jobs = 4;                  // few enough that 8 clients fill the server
  double idle_timeout_seconds = 5;   // short enough that stalls come and go within a run
  double warm_up_seconds = 60;       // the allocator's arenas and gRPC's pools fill up first
  double sample_every_seconds = 10;  // VmRSS; the peak (VmHWM) is taken once a minute
  std::string pcm_net = PCM_NET_BINARY;
  std::string server_log;  // empty: in the run's temporary directory, removed with it
};

size_t EntriesUnder(const std::filesystem::path& dir) {
  size_t count = 0;
  std::error_code error;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, error);
       !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error)) {
    ++count;
  }
  return count;
}

// The server's open descriptors; 0 when they cannot be counted (it has exited).
size_t DescriptorsOf(const ServeChild& server) {
  const Result<size_t> open = server.OpenDescriptors();
  return open.ok() ? *open : 0;
}

// Waits up to `seconds` for the work dir to empty and the descriptors to come back to `fds`:
// the server may still be closing what the last calls held.
void Settle(const ServeChild& server, const std::filesystem::path& work_dir, size_t fds,
            double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    const Result<size_t> open = server.OpenDescriptors();
    if (EntriesUnder(work_dir) == 0 && open.ok() && *open <= fds) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// The good jobs, run locally once.
Result<std::vector<GoodJob>> PrepareJobs(const SoakFlags& flags, const testing::ScratchDir& dir) {
  const auto start = Clock::now();
  PCM_ASSIGN_OR_RETURN(std::vector<GoodJob> jobs,
                       PrepareGoodJobs(dir.path(), PCM_TEST_DATA_DIR, flags.seed));
  std::printf("good jobs, run locally in %.1f s:\n",
              std::chrono::duration<double>(Clock::now() - start).count());
  for (const GoodJob& job : jobs) {
    std::printf("  %s (%zu bytes)\n", job.name.c_str(), job.expected.size());
  }
  return jobs;
}

Result<std::unique_ptr<ServeChild>> StartServer(const SoakFlags& flags,
                                                const std::filesystem::path& work_dir,
                                                const std::string& log) {
  const std::vector<std::string> serve_flags = {
      "--work-dir",      work_dir.string(),
      "--max-jobs",      std::to_string(flags.max_jobs),
      "--idle-timeout",  fmt::format("{}", flags.idle_timeout_seconds),
      "--drain-timeout", "5"};
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<ServeChild> server,
                       ServeChild::Start(flags.pcm_net, serve_flags, log, 30));
  std::printf("pcm serve: pid %d on %s (--max-jobs %d --idle-timeout %g), %zu descriptors\n",
              server->pid(), server->address().c_str(), flags.max_jobs, flags.idle_timeout_seconds,
              DescriptorsOf(*server));
  std::fflush(stdout);
  return server;
}

// The clients' run, with the server watched all along: fills the report's RSS and wall time.
void RunWatched(ServeChild& server, const SoakFlags& flags, const ClientPlan& plan,
                const std::vector<GoodJob>& jobs, Tally& tally, SoakReport* report) {
  const auto start = Clock::now();
  ServerMonitor monitor(server, flags.sample_every_seconds,
                        [&](const RssSample& sample, const MinutePeak& peak) {
                          PrintMinute(tally.Total(), sample, peak, server.OpenDescriptors());
                        });
  RunClients(plan, jobs, tally);
  report->rss = monitor.Samples();
  report->peaks = monitor.MinutePeaks();
  report->wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
}

// What the server kept once the clients have stopped; then its exit at SIGTERM.
void MeasureAfterwards(ServeChild& server, const std::filesystem::path& work_dir,
                       SoakReport* report) {
  Settle(server, work_dir, report->fds_first, 15);
  report->fds_last = DescriptorsOf(server);
  report->files_left = EntriesUnder(work_dir);
  const Result<uint64_t> rss_idle = server.ResidentBytes();
  report->rss_idle = rss_idle.ok() ? *rss_idle : 0;
  const Result<int> exit_code = server.Terminate(15);
  report->server_exit_status = exit_code.status();
  report->server_exit_code = exit_code.ok() ? *exit_code : -1;
}

int RunSoak(const SoakFlags& flags, const client::StopSignals& stop) {
  const testing::ScratchDir scratch;
  std::printf("pcm soak: %g min, %d clients, seed %llu, in %s\n", flags.minutes, flags.clients,
              static_cast<unsigned long long>(flags.seed), scratch.path().c_str());
  Result<std::vector<GoodJob>> jobs = PrepareJobs(flags, scratch);
  if (!jobs.ok()) {
    std::fprintf(stderr, "pcm soak: the local runs failed: %s\n", jobs.status().ToString().c_str());
    return 1;
  }
  const std::filesystem::path work_dir = scratch.path() / "work";
  const std::string log = flags.server_log.empty() ? scratch.File("serve.log") : flags.server_log;
  Result<std::unique_ptr<ServeChild>> server = StartServer(flags, work_dir, log);
  if (!server.ok()) {
    std::fprintf(stderr, "pcm soak: %s\n", server.status().ToString().c_str());
    return 1;
  }
  SoakReport report;
  report.fds_first = DescriptorsOf(**server);
  report.warm_up_seconds = flags.warm_up_seconds;
  const ClientPlan plan{
      .address = (*server)->address(),
      .clients = flags.clients,
      .seed = flags.seed,
      .end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(flags.minutes * 60)),
      .idle_timeout_seconds = flags.idle_timeout_seconds,
      .output_dir = scratch.path(),
      .stop = stop.cancelled()};
  Tally tally;
  RunWatched(**server, flags, plan, *jobs, tally, &report);
  MeasureAfterwards(**server, work_dir, &report);
  report.by_kind = tally.ByKind();
  report.unexpected = tally.UnexpectedDetails();
  const bool met = PrintReport(report);
  if (stop.received() != 0) return stop.ExitCode();
  return met ? 0 : 1;
}

}  // namespace
}  // namespace pcm::soak

int main(int argc, char** argv) {
  pcm::soak::SoakFlags flags;
  CLI::App app{"pcm_soak: one pcm serve, many concurrent clients, N minutes"};
  app.add_option("--minutes", flags.minutes, "how long the clients run")
      ->check(CLI::PositiveNumber);
  app.add_option("--clients", flags.clients, "concurrent clients")->check(CLI::Range(1, 256));
  app.add_option("--seed", flags.seed, "seeds the clouds and every client's mix");
  app.add_option("--max-jobs", flags.max_jobs, "the server's --max-jobs")->check(CLI::Range(1, 64));
  app.add_option("--idle-timeout", flags.idle_timeout_seconds, "the server's --idle-timeout, s")
      ->check(CLI::Range(0.5, 60.0));
  app.add_option("--warm-up", flags.warm_up_seconds, "seconds before RSS must stay flat")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--sample-every", flags.sample_every_seconds, "seconds between RSS samples")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--pcm-net", flags.pcm_net, "the pcm-net binary that serves");
  app.add_option("--server-log", flags.server_log, "keep the server's log (its stderr) here");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  const pcm::client::StopSignals stop;  // before any thread starts
  return pcm::soak::RunSoak(flags, stop);
}
