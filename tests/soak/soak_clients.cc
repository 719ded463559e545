#include "tests/soak/soak_clients.h"

#include <thread>
#include <variant>

#include <fmt/format.h>

#include "core/base/random.h"
#include "server/wire.h"
#include "tests/soak/hostile_calls.h"

namespace pcm::soak {
namespace {

using Clock = std::chrono::steady_clock;
using CallKind = std::variant<GoodKind, HostileKind>;

// The mix, in shares of 100 calls: mostly good jobs, then each hostile kind. Stalls are rare: each
// holds a slot for the whole idle timeout.
struct Share {
  CallKind kind;
  int weight;
};
constexpr Share kMix[] = {
    {GoodKind::kSimplify, 25},          {GoodKind::kRefine, 20},
    {GoodKind::kCompare, 15},           {HostileKind::kBadChunkLength, 5},
    {HostileKind::kSecondHeader, 5},    {HostileKind::kWrongCount, 5},
    {HostileKind::kNanCoordinate, 5},   {HostileKind::kDataBeforeHeader, 5},
    {HostileKind::kCancelMidStream, 4}, {HostileKind::kCancelMidJob, 4},
    {HostileKind::kShortDeadline, 5},   {HostileKind::kStall, 1},
};

CallKind Draw(Rng& rng) {
  int total = 0;
  for (const Share& share : kMix) total += share.weight;
  int left = static_cast<int>(rng.Below(static_cast<uint64_t>(total)));
  for (const Share& share : kMix) {
    if (left < share.weight) return share.kind;
    left -= share.weight;
  }
  return kMix[0].kind;
}

std::string GoodName(GoodKind kind) {
  switch (kind) {
    case GoodKind::kSimplify:
      return "good simplify";
    case GoodKind::kRefine:
      return "good refine";
    case GoodKind::kCompare:
      return "good compare";
  }
  return "good ?";
}

// A job of `jobs` that `fits`, drawn from `rng`. REQUIRES: one fits.
template <typename Fits>
const GoodJob& Pick(const std::vector<GoodJob>& jobs, Rng& rng, Fits fits) {
  std::vector<const GoodJob*> fitting;
  for (const GoodJob& job : jobs) {
    if (fits(job)) fitting.push_back(&job);
  }
  return *fitting[rng.Below(fitting.size())];
}

// One call of `kind`: what came of it, and for an unexpected outcome what came instead.
std::pair<Outcome, std::string> Call(const CallKind& kind, const std::vector<GoodJob>& jobs,
                                     const client::RemoteOptions& remote,
                                     v1::PointCloudService::Stub& stub, Rng& rng,
                                     const ClientPlan& plan, const std::string& output_stem) {
  if (const GoodKind* good = std::get_if<GoodKind>(&kind)) {
    const GoodJob& job = Pick(jobs, rng, [&](const GoodJob& j) { return j.kind == *good; });
    const Result<bool> same = RunRemotely(job, remote, output_stem);
    if (same.ok() && *same) return {Outcome::kDone, ""};
    if (same.ok()) return {Outcome::kUnexpected, job.name + ": the answer is not the local run's"};
    const grpc::Status status = wire::ToGrpcStatus(same.status());
    if (IsRefusal(status.error_code(), status.error_message())) return {Outcome::kRefused, ""};
    return {Outcome::kUnexpected, job.name + ": " + same.status().ToString()};
  }
  const HostileKind hostile = std::get<HostileKind>(kind);
  const GoodJob& job =
      Pick(jobs, rng, [](const GoodJob& j) { return j.kind != GoodKind::kCompare; });
  const HostileResult result = RunHostileCall(hostile, job, stub, rng, plan.idle_timeout_seconds);
  if (IsExpected(hostile, result, plan.idle_timeout_seconds)) {
    return {Outcome::kFailedAsExpected, ""};
  }
  if (IsRefusal(result.status.error_code(), result.status.error_message())) {
    return {Outcome::kRefused, ""};
  }
  return {Outcome::kUnexpected,
          fmt::format("{}: {} after {:.2f} s", job.name,
                      wire::FromGrpcStatus(result.status).ToString(), result.seconds)};
}

std::string KindName(const CallKind& kind) {
  if (const GoodKind* good = std::get_if<GoodKind>(&kind)) return GoodName(*good);
  return HostileName(std::get<HostileKind>(kind));
}

// A channel with a connection of its own (a local subchannel pool: gRPC would otherwise share one
// connection among every channel to the address). Hostile calls need no large messages.
std::unique_ptr<v1::PointCloudService::Stub> OwnConnection(const std::string& address) {
  grpc::ChannelArguments arguments;
  arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return v1::PointCloudService::NewStub(
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), arguments));
}

// Each client's hostile calls go over its own connection, made anew after this many calls, so that
// the server accepts and closes connections all through the run.
constexpr int kCallsPerConnection = 20;

void RunClient(int index, const ClientPlan& plan, const std::vector<GoodJob>& jobs, Tally& tally) {
  Rng rng(plan.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(index));
  client::RemoteOptions remote;
  remote.server = plan.address;
  const std::string output_stem = (plan.output_dir / fmt::format("client-{}", index)).string();
  std::unique_ptr<v1::PointCloudService::Stub> stub;
  for (int call = 0; Clock::now() < plan.end && !(plan.stop && plan.stop->load()); ++call) {
    if (call % kCallsPerConnection == 0) stub = OwnConnection(plan.address);
    const CallKind kind = Draw(rng);
    const auto [outcome, detail] = Call(kind, jobs, remote, *stub, rng, plan, output_stem);
    tally.Record(KindName(kind), outcome, detail);
    if (outcome == Outcome::kRefused) {  // back off a little before the next call
      std::this_thread::sleep_for(std::chrono::milliseconds(50 + rng.Below(150)));
    }
  }
}

}  // namespace

void RunClients(const ClientPlan& plan, const std::vector<GoodJob>& jobs, Tally& tally) {
  std::vector<std::jthread> clients;
  for (int i = 0; i < plan.clients; ++i) {
    clients.emplace_back([&, i] { RunClient(i, plan, jobs, tally); });
  }
}

}  // namespace pcm::soak
