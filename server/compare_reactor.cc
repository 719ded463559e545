#include "server/compare_reactor.h"

#include <chrono>
#include <string>

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include "core/compare/compare.h"
#include "core/compare/compare_summary.h"
#include "core/pipeline/engine.h"
#include "server/compare_upload.h"
#include "server/job_support.h"
#include "server/read_ahead.h"
#include "server/wire.h"
#include "server/work_dir.h"

namespace pcm::server {
namespace {

using Clock = std::chrono::steady_clock;

class CompareReactor final : public grpc::ServerReadReactor<v1::CompareRequest>,
                             private CompareReader {
 public:
  CompareReactor(grpc::CallbackServerContext* context, v1::CompareResponse* response,
                 const JobEnvironment& env)
      : context_(context),
        response_(response),
        env_(env),
        peer_(context->peer()),
        job_id_(env.next_job_id->fetch_add(1)),
        start_(Clock::now()),
        reads_([this](v1::CompareRequest* buffer) { StartRead(buffer); }) {
    const grpc::Status refused = AdmitJob(*context, env, job_id_, peer_, "compare");
    if (!refused.ok()) {
      Finish(refused);
      return;
    }
    env.workers->Start([this] { Run(); });
  }

  void OnReadDone(bool ok) override { reads_.OnReadDone(ok); }
  void OnCancel() override { reads_.Cancel(); }
  void OnDone() override { delete this; }

 private:
  // What the log line tells.
  struct Record {
    std::string mode = "auto";
    std::string mesh_format;
    uint64_t original_points = 0;
    uint64_t test_points = 0;
  };

  void Run() {
    Record record;
    Status status = RunJob(record);
    work_dir_.Reset();
    status = FinalStatus(std::move(status), CallEnded(), env_, *context_);
    const double seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    LogJobEnd(job_id_, peer_, "compare",
              fmt::format("mode {} mesh {}: original {} points, test {}", record.mode,
                          record.mesh_format.empty() ? "none" : record.mesh_format,
                          record.original_points, record.test_points),
              seconds, status);
    env_.slots->Release();
    reads_.Stop();
    Finish(wire::ToGrpcStatus(status));  // the last use of `this`: OnDone may delete it
  }

  Status RunJob(Record& record) {
    CompareUpload upload(*this, env_.config->max_points_per_job);
    PCM_RETURN_IF_ERROR(upload.ReadHeader());
    // The comparison runs in memory: declared clouds that cannot fit the job's share are
    // refused before their room is reserved or a point read.
    if (upload.declared_original() && upload.declared_test()) {
      EngineOptions engine;
      engine.memory_limit = JobMemoryLimit(*env_.config);
      PCM_RETURN_IF_ERROR(
          CheckComparisonFits(engine, *upload.declared_original(), *upload.declared_test())
              .WithContext("header"));
    }
    record.mode = CompareModeName(upload.options().mode);
    record.mesh_format = upload.mesh_format();
    PCM_ASSIGN_OR_RETURN(
        work_dir_,
        env_.work_dirs->Create(job_id_, fmt::format("peer {}\ncompare mode {} mesh {}\n", peer_,
                                                    record.mode, record.mesh_format)));
    Result<CompareInput> input = upload.ReadBody(work_dir_.path());
    record.original_points = upload.original_points();
    record.test_points = upload.test_points();
    if (!input.ok()) return input.status();

    JobContext context;
    context.cancelled = reads_.cancelled_flag();
    context.threads = JobThreads(*env_.config, 0);
    tbb::task_arena arena(context.threads);
    const TriangleMesh* mesh = input->mesh ? &*input->mesh : nullptr;
    Result<CompareReport> report = arena.execute(
        [&] { return Compare(input->original, input->test, mesh, upload.options(), context); });
    if (!report.ok()) return report.status();
    response_->set_report_json(CompareJson(*report).dump(2));
    response_->set_report_text(CompareText(*report));
    return Status::Ok();
  }

  // CompareReader: the next message, reading ahead a few once the job asked for the first.
  Result<bool> Read(v1::CompareRequest* request) override {
    return ReadForJob(reads_, request, env_, *context_);
  }

  // True when the call was cancelled (by the client, its deadline or a server shutdown), as
  // opposed to the client half-closing its side.
  bool CallEnded() const { return reads_.cancelled() || context_->IsCancelled(); }

  grpc::CallbackServerContext* const context_;
  v1::CompareResponse* const response_;
  const JobEnvironment& env_;
  const std::string peer_;
  const uint64_t job_id_;
  const Clock::time_point start_;
  ScopedWorkDir work_dir_;
  ReadAhead<v1::CompareRequest> reads_;  // its cancelled flag is also the job's JobContext's
};

}  // namespace

grpc::ServerReadReactor<v1::CompareRequest>* NewCompareReactor(grpc::CallbackServerContext* context,
                                                               v1::CompareResponse* response,
                                                               const JobEnvironment& environment) {
  return new CompareReactor(context, response, environment);
}

}  // namespace pcm::server
