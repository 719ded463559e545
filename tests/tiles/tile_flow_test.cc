#include "core/tiles/tile_flow.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace pcm {
namespace {

constexpr uint32_t kSeed = 20240611;
constexpr size_t kTiles = 200;

// Raises `max` to `value` if it is larger.
void UpdateMax(std::atomic<int>& max, int value) {
  int seen = max.load();
  while (value > seen && !max.compare_exchange_weak(seen, value)) {
  }
}

// Spins until `done()` or about `seconds` have passed; returns done(). The bounded wait keeps a
// test from hanging when the second thread does not come.
bool WaitFor(const std::function<bool()>& done, double seconds = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
  }
  return true;
}

// Whether TBB may run two threads at once here (it may not in a container limited to one CPU).
bool TwoThreadsAvailable() {
  return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism) >= 2;
}

// A process and an emit that record what RunTileFlow does with them. Tile t's output is t points
// at (t, i, 0), so that emit can tell it got the tile's own output.
class Probe {
 public:
  explicit Probe(size_t tiles) : process_calls_(tiles), emit_calls_(tiles) {}

  // Hooks, set before Run: a status or an exception for a tile, and a call after a tile's emit.
  std::function<Status(size_t tile)> process_error = [](size_t) { return Status::Ok(); };
  std::function<Status(size_t tile)> emit_error = [](size_t) { return Status::Ok(); };
  std::function<void(size_t tile)> before_process = [](size_t) {};
  std::function<void(size_t tile)> after_emit = [](size_t) {};

  // Runs the flow in an arena of `threads` threads.
  Status Run(int threads, size_t max_in_flight, const JobContext& context = {}) {
    tbb::task_arena arena(threads);
    return arena.execute([&] {
      return RunTileFlow(
          {.tiles = process_calls_.size(), .max_in_flight = max_in_flight},
          [this](size_t tile) { return Process(tile); },
          [this](size_t tile, PointBatch&& output) { return Emit(tile, std::move(output)); },
          context);
    });
  }

  // Tiles emitted successfully, in the order emit saw them.
  const std::vector<size_t>& emitted() const { return emitted_; }
  int process_calls(size_t tile) const { return process_calls_[tile].load(); }
  int emit_calls(size_t tile) const { return emit_calls_[tile].load(); }
  // The last tile that process (or emit) was called for, or -1.
  long last_processed() const { return LastCalled(process_calls_); }
  long last_emit_call() const { return LastCalled(emit_calls_); }
  // Most tiles seen between the start of process and the end of emit.
  int max_in_flight_seen() const { return max_in_flight_.load(); }
  // Most tiles seen inside process at once.
  int max_in_process_seen() const { return max_in_process_.load(); }
  // Whether two emits overlapped, or an emit got another tile's output.
  bool emits_overlapped() const { return emits_overlapped_.load(); }
  bool wrong_output() const { return wrong_output_.load(); }

 private:
  Result<PointBatch> Process(size_t tile) {
    ++process_calls_[tile];
    UpdateMax(max_in_flight_, ++in_flight_);
    UpdateMax(max_in_process_, ++in_process_);
    before_process(tile);
    // A little random work, so that tiles finish out of order.
    std::mt19937 rng(kSeed + static_cast<uint32_t>(tile));
    const uint32_t rounds = rng() % 20'000;
    uint32_t sink = 0;
    for (uint32_t i = 0; i < rounds; ++i) sink += rng();
    work_sink_.fetch_add(sink, std::memory_order_relaxed);
    PointBatch output;
    for (size_t i = 0; i < tile; ++i) {
      output.Append(Vec3f(static_cast<float>(tile), static_cast<float>(i), 0.0f));
    }
    Status status = process_error(tile);
    --in_process_;
    if (!status.ok()) return status;
    return output;
  }

  Status Emit(size_t tile, PointBatch&& output) {
    ++emit_calls_[tile];
    if (++in_emit_ > 1) emits_overlapped_ = true;
    bool own = output.size() == tile;
    for (size_t i = 0; own && i < output.size(); ++i) {
      own = output.positions()[i] == Vec3f(static_cast<float>(tile), static_cast<float>(i), 0.0f);
    }
    if (!own) wrong_output_ = true;
    Status status = emit_error(tile);
    if (status.ok()) emitted_.push_back(tile);
    after_emit(tile);
    --in_emit_;
    --in_flight_;
    return status;
  }

  static long LastCalled(const std::vector<std::atomic<int>>& calls) {
    for (size_t t = calls.size(); t > 0; --t) {
      if (calls[t - 1].load() > 0) return static_cast<long>(t - 1);
    }
    return -1;
  }

  std::vector<std::atomic<int>> process_calls_;
  std::vector<std::atomic<int>> emit_calls_;
  std::atomic<int> in_flight_{0}, max_in_flight_{0};
  std::atomic<int> in_process_{0}, max_in_process_{0};
  std::atomic<int> in_emit_{0};
  std::atomic<bool> emits_overlapped_{false}, wrong_output_{false};
  std::atomic<uint32_t> work_sink_{0};
  std::vector<size_t> emitted_;  // emit is serial: no lock
};

std::vector<size_t> Iota(size_t n) {
  std::vector<size_t> tiles(n);
  std::iota(tiles.begin(), tiles.end(), size_t{0});
  return tiles;
}

struct Config {
  int threads;
  size_t max_in_flight;
};
constexpr Config kConfigs[] = {{1, 1}, {1, 2}, {1, 8}, {2, 1}, {2, 2}, {2, 8}};

std::string Describe(const Config& config) {
  return "threads " + std::to_string(config.threads) + " max_in_flight " +
         std::to_string(config.max_in_flight) + " seed " + std::to_string(kSeed);
}

TEST(TileFlowTest, EmitsEveryTileOnceInOrderWithItsOwnOutput) {
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    Probe probe(kTiles);
    Status status = probe.Run(config.threads, config.max_in_flight);
    ASSERT_TRUE(status.ok()) << status.ToString();
    EXPECT_EQ(probe.emitted(), Iota(kTiles));
    for (size_t tile = 0; tile < kTiles; ++tile) {
      EXPECT_EQ(probe.process_calls(tile), 1) << "tile " << tile;
      EXPECT_EQ(probe.emit_calls(tile), 1) << "tile " << tile;
    }
    EXPECT_FALSE(probe.wrong_output());
    EXPECT_FALSE(probe.emits_overlapped());
  }
}

TEST(TileFlowTest, InFlightTilesNeverExceedTheLimit) {
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    Probe probe(kTiles);
    ASSERT_TRUE(probe.Run(config.threads, config.max_in_flight).ok());
    EXPECT_GE(probe.max_in_flight_seen(), 1);
    EXPECT_LE(probe.max_in_flight_seen(), static_cast<int>(config.max_in_flight));
  }
}

TEST(TileFlowTest, TilesOverlapWhenTwoThreadsAndTheLimitAllowIt) {
  if (!TwoThreadsAvailable()) GTEST_SKIP() << "TBB may use only one thread here";
  Probe probe(kTiles);
  std::atomic<bool> claimed{false}, overlapped{false};
  // The first tile to start waits until another tile has been in process with it: only possible
  // if tiles run in parallel. (Not tile 0: it may start after tiles 1-3 are done, and then the
  // limit stops any other tile from starting. And not by watching the tiles in process now: another
  // tile may pass through process too fast to be seen.)
  probe.before_process = [&](size_t) {
    if (!claimed.exchange(true))
      overlapped = WaitFor([&] { return probe.max_in_process_seen() >= 2; });
  };
  ASSERT_TRUE(probe.Run(2, 4).ok());
  EXPECT_TRUE(overlapped);
  EXPECT_GE(probe.max_in_process_seen(), 2);
  EXPECT_LE(probe.max_in_flight_seen(), 4);
  EXPECT_EQ(probe.emitted(), Iota(kTiles));
}

TEST(TileFlowTest, ProcessErrorStopsTheRunAtItsTile) {
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    Probe probe(kTiles);
    probe.process_error = [](size_t tile) {
      return tile == 37 ? NotFoundError("tile 37: no file /tmp/t37.bin") : Status::Ok();
    };
    Status status = probe.Run(config.threads, config.max_in_flight);
    EXPECT_EQ(status.code(), StatusCode::kNotFound);
    EXPECT_EQ(status.message(), "tile 37: no file /tmp/t37.bin");
    EXPECT_EQ(probe.emitted(), Iota(37));
    EXPECT_EQ(probe.last_emit_call(), 36);
    for (size_t tile = 0; tile <= 37; ++tile) EXPECT_EQ(probe.process_calls(tile), 1);
    // Tiles admitted after the failure are not started: at most max_in_flight from tile 37 on.
    EXPECT_LE(probe.last_processed(), static_cast<long>(36 + config.max_in_flight));
  }
}

TEST(TileFlowTest, EmitErrorStopsTheRunAtItsTile) {
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    Probe probe(kTiles);
    probe.emit_error = [](size_t tile) {
      return tile == 5 ? ResourceExhaustedError("disk full writing tile 5 at byte 4096")
                       : Status::Ok();
    };
    Status status = probe.Run(config.threads, config.max_in_flight);
    EXPECT_EQ(status.code(), StatusCode::kResourceExhausted);
    EXPECT_EQ(status.message(), "disk full writing tile 5 at byte 4096");
    EXPECT_EQ(probe.emitted(), Iota(5));
    EXPECT_EQ(probe.last_emit_call(), 5);
    EXPECT_LE(probe.last_processed(), static_cast<long>(4 + config.max_in_flight));
  }
}

TEST(TileFlowTest, TheEarliestFailureInTileOrderWins) {
  // An emit error at tile 5 comes before a process error at tile 7, whatever finishes first.
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    Probe probe(kTiles);
    probe.process_error = [](size_t tile) {
      return tile == 7 ? InternalError("process 7") : Status::Ok();
    };
    probe.emit_error = [](size_t tile) {
      return tile == 5 ? InternalError("emit 5") : Status::Ok();
    };
    Status status = probe.Run(config.threads, config.max_in_flight);
    EXPECT_EQ(status.message(), "emit 5");
    EXPECT_EQ(probe.emitted(), Iota(5));
  }
}

TEST(TileFlowTest, AnEarlierProcessErrorWinsOverOneReturnedBeforeIt) {
  if (!TwoThreadsAvailable()) GTEST_SKIP() << "TBB may use only one thread here";
  Probe probe(kTiles);
  std::atomic<bool> tile12_failed{false};
  probe.process_error = [&](size_t tile) {
    if (tile == 12) {
      tile12_failed = true;
      return DataLossError("tile 12");
    }
    // Tile 10 fails only once tile 12 has (if the other thread gets there within the wait).
    if (tile == 10) {
      WaitFor([&] { return tile12_failed.load(); }, 5.0);
      return DataLossError("tile 10");
    }
    return Status::Ok();
  };
  Status status = probe.Run(2, 8);
  EXPECT_EQ(status.message(), "tile 10");
  EXPECT_EQ(probe.emitted(), Iota(10));
}

TEST(TileFlowTest, ExceptionsBecomeInternalErrorsNamingTheTile) {
  Probe thrower(kTiles);
  thrower.process_error = [](size_t tile) -> Status {
    if (tile == 3) throw std::runtime_error("bad tile file");
    return Status::Ok();
  };
  Status status = thrower.Run(2, 2);
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_EQ(status.message(), "process of tile 3 threw: bad tile file");
  EXPECT_EQ(thrower.emitted(), Iota(3));

  Probe emit_thrower(kTiles);
  emit_thrower.emit_error = [](size_t tile) -> Status {
    if (tile == 4) throw 42;
    return Status::Ok();
  };
  status = emit_thrower.Run(2, 2);
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_NE(status.message().find("emit of tile 4 threw"), std::string::npos) << status.message();
  EXPECT_EQ(emit_thrower.emitted(), Iota(4));
}

TEST(TileFlowTest, CancellationDuringTheRunStopsItPromptly) {
  for (const Config& config : kConfigs) {
    SCOPED_TRACE(Describe(config));
    std::atomic<bool> cancelled{false};
    Probe probe(kTiles);
    probe.after_emit = [&](size_t tile) {
      if (tile == 10) cancelled = true;
    };
    Status status = probe.Run(config.threads, config.max_in_flight, {.cancelled = &cancelled});
    EXPECT_EQ(status.code(), StatusCode::kCancelled);
    EXPECT_NE(status.message().find("cancelled"), std::string::npos) << status.message();
    // Nothing past the tiles in flight when the flag was set, and (the contract checks before
    // each emit) nothing past tile 10 at all.
    ASSERT_FALSE(probe.emitted().empty());
    EXPECT_LE(probe.emitted().back(), 10 + config.max_in_flight);
    EXPECT_EQ(probe.emitted(), Iota(11));
    EXPECT_LE(probe.last_processed(), static_cast<long>(9 + config.max_in_flight));
  }
}

// With practically endless tiles, a run can only return if the tile source stops generating after
// the failure (else it hangs until the ctest TIMEOUT).
TEST(TileFlowTest, AFailureStopsTheTileSource) {
  constexpr size_t kEndless = std::numeric_limits<size_t>::max();
  std::atomic<bool> cancelled{false};
  for (const bool cancel : {false, true}) {
    SCOPED_TRACE(cancel ? "cancel at tile 2" : "process error at tile 3");
    cancelled = false;
    std::atomic<size_t> last_emitted{kEndless};
    Status status = RunTileFlow(
        {.tiles = kEndless, .max_in_flight = 4},
        [&](size_t tile) -> Result<PointBatch> {
          if (!cancel && tile == 3) return DataLossError("tile 3");
          return PointBatch();
        },
        [&](size_t tile, PointBatch&&) {
          last_emitted = tile;
          if (cancel && tile == 2) cancelled = true;
          return Status::Ok();
        },
        {.cancelled = &cancelled});
    EXPECT_EQ(status.code(), cancel ? StatusCode::kCancelled : StatusCode::kDataLoss);
    EXPECT_EQ(last_emitted.load(), 2u);
  }
}

TEST(TileFlowTest, CancelledBeforeTheStartRunsNothing) {
  std::atomic<bool> cancelled{true};
  Probe probe(kTiles);
  Status status = probe.Run(2, 4, {.cancelled = &cancelled});
  EXPECT_EQ(status.code(), StatusCode::kCancelled);
  EXPECT_NE(status.message().find("cancelled"), std::string::npos) << status.message();
  EXPECT_EQ(probe.last_processed(), -1);
  EXPECT_EQ(probe.last_emit_call(), -1);
}

TEST(TileFlowTest, FewerTilesThanTheLimit) {
  Probe probe(3);
  ASSERT_TRUE(probe.Run(2, 100).ok());
  EXPECT_EQ(probe.emitted(), Iota(3));
}

TEST(TileFlowTest, ZeroTilesIsOkAndCallsNothing) {
  int calls = 0;
  Status status = RunTileFlow(
      {.tiles = 0, .max_in_flight = 4},
      [&](size_t) -> Result<PointBatch> {
        ++calls;
        return PointBatch();
      },
      [&](size_t, PointBatch&&) {
        ++calls;
        return Status::Ok();
      });
  EXPECT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(calls, 0);
}

TEST(TileFlowTest, ZeroMaxInFlightIsInvalid) {
  Probe probe(kTiles);
  Status status = probe.Run(1, 0);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("max_in_flight"), std::string::npos) << status.message();
  EXPECT_EQ(probe.last_processed(), -1);
  EXPECT_EQ(probe.last_emit_call(), -1);
}

}  // namespace
}  // namespace pcm
