// `pcm refine`, `pcm compare` and `pcm render`: each registers its flags and runs over core/.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/status.h"
#include "core/compare/compare.h"
#include "core/geometry/point_batch.h"

namespace pcm::client {

class CloudCommands {
 public:
  explicit CloudCommands(CLI::App& app);
  // Whether one of these subcommands was chosen, and running it (the process exit code).
  bool selected() const;
  // Whether the chosen one stops when cancelled (refine run in process).
  bool StopsWhenCancelled() const;
  int Run(const std::atomic<bool>* cancelled);

 private:
  struct RefineArgs;
  struct CompareArgs;
  struct RenderArgs;
  CLI::App* refine_ = nullptr;
  CLI::App* compare_ = nullptr;
  CLI::App* render_ = nullptr;
  std::shared_ptr<RefineArgs> refine_args_;
  std::shared_ptr<CompareArgs> compare_args_;
  std::shared_ptr<RenderArgs> render_args_;
};

// The compare report of `test` against `original`, printed as text or JSON on stdout (used by
// `pcm compare` and `pcm simplify --report`). Returns the exit code.
int PrintComparison(const PointBatch& original, const PointBatch& test, const TriangleMesh* mesh,
                    const CompareOptions& options, bool json, int threads);

}  // namespace pcm::client
