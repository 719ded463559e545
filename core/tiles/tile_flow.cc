#include "core/tiles/tile_flow.h"

#include <tbb/flow_graph.h>

#include <atomic>
#include <cassert>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

// The graph, one message per tile:
//
//   input_node ──> limiter_node ──> function_node ──> sequencer_node ──> function_node ─┐
//   (tile index)   (max_in_flight)  (process, unlimited) (tile order)    (emit, serial)  │
//                        ^                                                               │
//                        └──────────────── decrementer() <── continue_msg ───────────────┘
//
// Every tile the input node generates travels the whole way, even one whose process failed or was
// skipped, so that the sequencer sees every index and the limiter gets one decrement per tile.
// Failures are kept aside in a FailureRecord (the earliest tile's wins): the nodes read it to skip
// the work after a failure, and RunTileFlow returns it.

namespace pcm {
namespace {

constexpr size_t kNoFailure = std::numeric_limits<size_t>::max();

// The earliest failure in tile order seen so far. Thread-safe.
class FailureRecord {
 public:
  // The tile of the earliest failure, or kNoFailure.
  size_t first_tile() const { return first_tile_.load(std::memory_order_acquire); }

  // Keeps `status` if `tile` is earlier than the failure recorded so far.
  void Record(size_t tile, Status status) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (tile >= first_tile_.load(std::memory_order_relaxed)) return;
    status_ = std::move(status);
    first_tile_.store(tile, std::memory_order_release);
  }

  // The earliest failure, or OK. Only once no node runs any more.
  Status status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  mutable std::mutex mutex_;
  std::atomic<size_t> first_tile_{kNoFailure};
  Status status_;
};

// What travels from process to emit. Flow-graph messages are copied, PointBatch is move-only, so
// the output sits behind a shared pointer; emit moves it out and frees it. Null when there is
// nothing to emit: the tile's process failed or was skipped (the reason is in the FailureRecord).
struct TileMessage {
  size_t tile = 0;
  std::shared_ptr<PointBatch> output;
};

std::string ExceptionText(const std::exception_ptr& exception) {
  try {
    std::rethrow_exception(exception);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception not derived from std::exception";
  }
}

Status ExceptionStatus(const char* step, size_t tile, const std::exception_ptr& exception) {
  return InternalError(std::string(step) + " of tile " + std::to_string(tile) +
                       " threw: " + ExceptionText(exception));
}

// The process node's body: runs process(tile) unless an earlier tile failed or the job was
// cancelled, and records a failure of its own.
TileMessage ProcessTile(size_t tile, const TileProcess& process, const JobContext& context,
                        FailureRecord& failures) {
  TileMessage message{tile, nullptr};
  if (tile >= failures.first_tile()) return message;  // an earlier tile failed
  if (context.IsCancelled()) {
    failures.Record(tile,
                    CancelledError("cancelled before tile " + std::to_string(tile) + " started"));
    return message;
  }
  try {
    Result<PointBatch> output = process(tile);
    if (output.ok()) {
      message.output = std::make_shared<PointBatch>(std::move(output).value());
    } else {
      failures.Record(tile, output.status());
    }
  } catch (...) {
    failures.Record(tile, ExceptionStatus("process", tile, std::current_exception()));
  }
  return message;
}

// The emit node's body: emits the tile's output unless it or an earlier tile failed, and returns
// whether it did. Serial, in tile order, so every failure before `message.tile` is already recorded
// when it runs.
bool EmitTile(const TileMessage& message, const TileEmit& emit, const JobContext& context,
              FailureRecord& failures) {
  const size_t tile = message.tile;
  // Take the output even when dropping it, so that its memory goes now.
  PointBatch output = message.output ? std::move(*message.output) : PointBatch();
  if (tile >= failures.first_tile()) return false;
  assert(message.output != nullptr && "a tile without output must have recorded a failure");
  if (context.IsCancelled()) {
    failures.Record(
        tile, CancelledError("cancelled before tile " + std::to_string(tile) + " was emitted"));
    return false;
  }
  try {
    Status status = emit(tile, std::move(output));
    if (status.ok()) return true;
    failures.Record(tile, std::move(status));
  } catch (...) {
    failures.Record(tile, ExceptionStatus("emit", tile, std::current_exception()));
  }
  return false;
}

}  // namespace

Status RunTileFlow(const TileFlowOptions& options, const TileProcess& process, const TileEmit& emit,
                   const JobContext& context) {
  assert(process && emit);
  if (options.max_in_flight == 0) {
    return InvalidArgumentError("tile flow: max_in_flight is 0, must be at least 1");
  }
  if (options.tiles == 0) return Status::Ok();

  FailureRecord failures;
  size_t next_tile = 0;  // only the input node's body touches it, and never concurrently
  size_t emitted = 0;    // only the serial emit node touches it

  namespace flow = tbb::flow;
  // Constructed here, the graph attaches to the calling thread's arena and runs its tasks there.
  flow::graph graph;
  flow::input_node<size_t> source(graph, [&](tbb::flow_control& control) -> size_t {
    const size_t tile = next_tile;
    if (tile == options.tiles || tile >= failures.first_tile()) {
      control.stop();
      return 0;
    }
    if (context.IsCancelled()) {
      failures.Record(tile,
                      CancelledError("cancelled before tile " + std::to_string(tile) + " started"));
      control.stop();
      return 0;
    }
    ++next_tile;
    return tile;
  });
  flow::limiter_node<size_t> limiter(graph, options.max_in_flight);
  flow::function_node<size_t, TileMessage> process_node(graph, flow::unlimited, [&](size_t tile) {
    return ProcessTile(tile, process, context, failures);
  });
  flow::sequencer_node<TileMessage> sequencer(graph, [](const TileMessage& m) { return m.tile; });
  flow::function_node<TileMessage, flow::continue_msg> emit_node(
      graph, flow::serial, [&](const TileMessage& message) {
        if (EmitTile(message, emit, context, failures)) ++emitted;
        return flow::continue_msg();
      });

  flow::make_edge(source, limiter);
  flow::make_edge(limiter, process_node);
  flow::make_edge(process_node, sequencer);
  flow::make_edge(sequencer, emit_node);
  flow::make_edge(emit_node, limiter.decrementer());
  source.activate();
  graph.wait_for_all();

  Status status = failures.status();
  assert(status.ok() == (emitted == options.tiles));
  (void)emitted;
  return status;
}

}  // namespace pcm
