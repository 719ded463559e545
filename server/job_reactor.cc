#include "server/job_reactor.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

#include <fmt/format.h>

#include "core/base/byte_size.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "server/job_output.h"
#include "server/job_support.h"
#include "server/pcmz_upload.h"
#include "server/pcmz_wire.h"
#include "server/read_ahead.h"
#include "server/stream_source.h"
#include "server/wire.h"
#include "server/work_dir.h"

namespace pcm::server {
namespace {

using Clock = std::chrono::steady_clock;

// Output messages queued behind the one gRPC is sending: the server buffers a few chunks
// (65,536 points: 1.6 MiB each) while hiding the latency of one message at a time.
constexpr size_t kWriteQueue = 4;

const char* KindName(JobKind kind) { return kind == JobKind::kSimplify ? "simplify" : "refine"; }

std::string Describe(const SimplifyOptions& o) {
  std::string text = o.target_points ? fmt::format("target_points {}", *o.target_points)
                                     : fmt::format("rate {}", o.rate);
  text += fmt::format(" seed {} leaf_capacity {}", o.seed, o.octree.leaf_capacity);
  if (!o.classify.use_plane_fit) text += " no_plane_fit";
  return text;
}

std::string Describe(const RefineOptions& o) {
  std::string text;
  if (o.factor) text = fmt::format("factor {}", *o.factor);
  if (o.target_points) text = fmt::format("target_points {}", *o.target_points);
  if (o.rate) text = fmt::format("rate {}", *o.rate);
  return text + fmt::format(" leaf_capacity {} max_rounds {}", o.leaf_capacity, o.max_rounds);
}

// How the cloud travels, for the log line: "" for chunks both ways.
std::string Describe(const v1::JobHeader& header) {
  std::string text = header.pcmz_input() ? " pcmz_input" : "";
  if (header.has_pcmz_output()) {
    const v1::PcmzOutput& out = header.pcmz_output();
    text += " pcmz_output";
    if (out.has_precision()) text += fmt::format(" precision {}", out.precision());
  }
  return text;
}

class JobReactor final : public grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>,
                         private RequestReader,
                         private ResponseWriter {
 public:
  JobReactor(grpc::CallbackServerContext* context, JobKind kind, const JobEnvironment& env)
      : context_(context),
        kind_(kind),
        env_(env),
        peer_(context->peer()),
        job_id_(env.next_job_id->fetch_add(1)),
        start_(Clock::now()),
        reads_([this](v1::JobRequest* buffer) { StartRead(buffer); }) {
    const grpc::Status refused = AdmitJob(*context, env, job_id_, peer_, KindName(kind_));
    if (!refused.ok()) {
      Finish(refused);
      return;
    }
    env.workers->Start([this] { Run(); });
  }

  void OnReadDone(bool ok) override { reads_.OnReadDone(ok); }

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mu_);
    write_in_flight_ = false;
    if (!ok) write_failed_ = true;
    changed_.notify_all();
    MaybeStartWrite(lock);
  }

  void OnCancel() override {
    reads_.Cancel();
    std::lock_guard lock(mu_);  // wakes Send and WaitForWrites, which test reads_.cancelled()
    changed_.notify_all();
  }

  void OnDone() override { delete this; }

 private:
  struct Record {
    std::string options;
    uint64_t points_in = 0;
    uint64_t points_out = 0;
    uint64_t tiles = 1;  // as the engine cut the cloud (a refine job: the most in a round)
    uint64_t peak_disk_bytes = 0;

    // Takes in what a finished simplify or refine job reports, for the log line.
    template <typename Summary>
    Status Take(const UploadSource& source, const Result<Summary>& done) {
      points_in = source.points_read();
      if (!done.ok()) return done.status();
      points_out = done->stats.output_points;
      tiles = done->tiles;
      peak_disk_bytes = done->peak_disk_bytes;
      return Status::Ok();
    }
  };

  void Run() {
    Record record;
    Status status = RunJob(record);
    work_dir_.Reset();
    WaitForWrites();  // Finish must not overtake a write in flight
    status = FinalStatus(std::move(status), CallEnded(), env_, *context_);
    const double seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    std::string details = fmt::format("{}: {} points in, {} out", record.options, record.points_in,
                                      record.points_out);
    if (record.tiles > 1) {
      details += fmt::format(", {} tiles, peak disk {}", record.tiles,
                             FormatByteSize(record.peak_disk_bytes));
    }
    LogJobEnd(job_id_, peer_, KindName(kind_), details, seconds, status);
    env_.slots->Release();
    reads_.Stop();
    Finish(wire::ToGrpcStatus(status));  // the last use of `this`: OnDone may delete it
  }

  Status RunJob(Record& record) {
    PCM_ASSIGN_OR_RETURN(const v1::JobHeader header, ReadJobHeader(*this, kind_));
    PCM_ASSIGN_OR_RETURN(StreamSourceOptions source_options,
                         CloudSourceOptions(header.cloud(), env_.config->max_points_per_job));
    std::optional<PcmzCoding> pcmz_output;
    if (header.has_pcmz_output()) {
      PCM_ASSIGN_OR_RETURN(pcmz_output, wire::FromProto(header.pcmz_output()));
    }
    JobContext context;
    context.cancelled = reads_.cancelled_flag();
    context.threads = JobThreads(*env_.config, header.threads());
    context.on_progress = [this](const Progress& progress) {
      v1::JobResponse message;
      *message.mutable_progress() = wire::ToProto(progress);
      Send(std::move(message), /*wait=*/false);
    };
    const SinkFactory sink = OpenResponseSink(*this, pcmz_output);
    PCM_ASSIGN_OR_RETURN(v1::JobResponse summary,
                         kind_ == JobKind::kSimplify
                             ? RunSimplify(header, std::move(source_options), sink, context, record)
                             : RunRefine(header, std::move(source_options), sink, context, record));
    if (!Send(std::move(summary), /*wait=*/true)) return Stopped();
    return Status::Ok();
  }

  // Simplify reads positions only.
  Result<v1::JobResponse> RunSimplify(const v1::JobHeader& header,
                                      StreamSourceOptions source_options, const SinkFactory& sink,
                                      const JobContext& context, Record& record) {
    PCM_ASSIGN_OR_RETURN(const SimplifyOptions options, wire::FromProto(header.simplify()));
    record.options = Describe(options) + Describe(header);
    PCM_RETURN_IF_ERROR(MakeWorkDir(record));
    PCM_ASSIGN_OR_RETURN(std::unique_ptr<UploadSource> source,
                         OpenUpload(*this, header, std::move(source_options)));
    Result<SimplifyJobSummary> done = RunSimplifyJob(*source, sink, options, context, Engine());
    PCM_RETURN_IF_ERROR(record.Take(*source, done));
    v1::JobResponse summary;
    *summary.mutable_simplify_summary() = wire::ToProto(*done);
    return summary;
  }

  // Refine reads normals and feature tags too, as far as the input has them.
  Result<v1::JobResponse> RunRefine(const v1::JobHeader& header, StreamSourceOptions source_options,
                                    const SinkFactory& sink, const JobContext& context,
                                    Record& record) {
    PCM_ASSIGN_OR_RETURN(const RefineOptions options, wire::FromProto(header.refine()));
    record.options = Describe(options) + Describe(header);
    PCM_RETURN_IF_ERROR(MakeWorkDir(record));
    source_options.info.attributes = {.normals = true, .features = true};
    PCM_ASSIGN_OR_RETURN(std::unique_ptr<UploadSource> source,
                         OpenUpload(*this, header, std::move(source_options)));
    Result<RefineJobSummary> done = RunRefineJob(*source, sink, options, context, Engine());
    PCM_RETURN_IF_ERROR(record.Take(*source, done));
    v1::JobResponse summary;
    *summary.mutable_refine_summary() = wire::ToProto(*done);
    return summary;
  }

  Status MakeWorkDir(const Record& record) {
    PCM_ASSIGN_OR_RETURN(
        work_dir_, env_.work_dirs->Create(job_id_, fmt::format("peer {}\n{} {}\n", peer_,
                                                               KindName(kind_), record.options)));
    return Status::Ok();
  }

  // The job's engine: its share of the server's memory, its files inside its own work dir (so
  // they go with it, and are swept with it after a crash). REQUIRES MakeWorkDir first.
  EngineOptions Engine() const {
    EngineOptions engine;
    engine.memory_limit = JobMemoryLimit(*env_.config);
    engine.max_output_points = JobOutputLimit(*env_.config);
    engine.work_dir = work_dir_.path();
    return engine;
  }

  // Starts the next queued write unless one is in flight (gRPC allows one). Unlocks `lock`.
  void MaybeStartWrite(std::unique_lock<std::mutex>& lock) {
    const bool start = !write_in_flight_ && !write_failed_ && !outbox_.empty();
    if (start) {
      write_buffer_ = std::move(outbox_.front());
      outbox_.pop_front();
      write_in_flight_ = true;
    }
    lock.unlock();
    if (start) StartWrite(&write_buffer_);
  }

  // RequestReader: the next message, reading ahead a few once the job asked for the first.
  Result<bool> Read(v1::JobRequest* request) override {
    return ReadForJob(reads_, request, env_, *context_);
  }

  // ResponseWriter: the output's messages, with backpressure.
  bool SendOutput(v1::JobResponse message) override {
    return Send(std::move(message), /*wait=*/true);
  }

  // Queues `message` for sending. wait: blocks while kWriteQueue messages wait already; else
  // (progress) drops the message when any output is pending. False when the call has ended.
  bool Send(v1::JobResponse message, bool wait) {
    std::unique_lock lock(mu_);
    if (wait) {
      changed_.wait(lock, [&] { return outbox_.size() < kWriteQueue || reads_.cancelled(); });
    } else if (write_in_flight_ || !outbox_.empty()) {
      return true;
    }
    if (reads_.cancelled() || write_failed_) return false;
    outbox_.push_back(std::move(message));
    MaybeStartWrite(lock);
    return true;
  }

  // Blocks until every queued message has been taken by gRPC (or the call ended).
  void WaitForWrites() {
    std::unique_lock lock(mu_);
    changed_.wait(lock, [&] {
      return (!write_in_flight_ && outbox_.empty()) || write_failed_ || reads_.cancelled();
    });
  }

  // True when the call was cancelled (by the client, its deadline or a server shutdown), as
  // opposed to the client half-closing its side.
  bool CallEnded() const { return reads_.cancelled() || context_->IsCancelled(); }

  Status Stopped() const override { return StoppedStatus(env_, *context_); }

  grpc::CallbackServerContext* const context_;
  const JobKind kind_;
  const JobEnvironment& env_;
  const std::string peer_;
  const uint64_t job_id_;
  const Clock::time_point start_;
  ScopedWorkDir work_dir_;
  ReadAhead<v1::JobRequest> reads_;  // its cancelled flag is also the job's JobContext's

  std::mutex mu_;  // the write side
  std::condition_variable changed_;
  bool write_in_flight_ = false;
  bool write_failed_ = false;
  v1::JobResponse write_buffer_;
  std::deque<v1::JobResponse> outbox_;
};

}  // namespace

grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* NewJobReactor(
    grpc::CallbackServerContext* context, JobKind kind, const JobEnvironment& environment) {
  return new JobReactor(context, kind, environment);
}

}  // namespace pcm::server
