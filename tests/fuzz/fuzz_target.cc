// libFuzzer's entry: one executable a target, fuzz_<name>, each built with PCM_FUZZ_ENTRY naming
// its entry point (tests/fuzz/CMakeLists.txt).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/stream_targets.h"
#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Made at the first input, removed when libFuzzer exits.
  static const pcm::Result<pcm::fuzz::ScratchDir> scratch = pcm::fuzz::MakeScratchDir();
  pcm::fuzz::Require(scratch.ok(), "a scratch directory under $TMPDIR");
  (void)pcm::fuzz::Checked(
      pcm::fuzz::PCM_FUZZ_ENTRY(pcm::fuzz::Bytes(data, size), scratch.value()));
  return 0;
}
