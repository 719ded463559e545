#include "core/base/job_context.h"

namespace pcm {

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kRead:
      return "read";
    case Phase::kBuild:
      return "build";
    case Phase::kAnalyze:
      return "analyze";
    case Phase::kSelect:
      return "select";
    case Phase::kWrite:
      return "write";
    case Phase::kRefine:
      return "refine";
    case Phase::kSpill:
      return "spill";
    case Phase::kPartition:
      return "partition";
    case Phase::kDistribute:
      return "distribute";
  }
  return "unknown";
}

}  // namespace pcm
