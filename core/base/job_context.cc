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
  }
  return "unknown";
}

}  // namespace pcm
