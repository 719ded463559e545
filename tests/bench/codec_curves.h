// The codec benchmark's rate-distortion curves for one dense cloud: pcm (simplify to .pcmz at a
// compact rate, decode it, refine it back) and Draco (positions at 7 to 14 bits), each scored by
// `pcm compare ORIGINAL TEST --json`, and their markdown tables with the per-rate targets.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"
#include "tests/bench/bd_rate.h"
#include "tests/bench/codec_inputs.h"
#include "tests/bench/codec_tally.h"
#include "tests/bench/pcm_cli.h"

namespace pcm::bench {

inline constexpr double kCompactRates[] = {0.01, 0.02, 0.05, 0.10, 0.20};
inline constexpr int kDracoMinBits = 7;
inline constexpr int kDracoMaxBits = 14;

// One compact rate: `pcm simplify IN C.pcmz --rate R`, `pcm decode C.pcmz C.ply`,
// `pcm refine C.pcmz Rf.ply --rate 1`.
struct PcmPoint {
  double rate = 0;
  uint64_t bytes = 0;         // of C.pcmz
  double bits_per_point = 0;  // 8 x bytes / the ORIGINAL's points
  Quality compact;            // C.ply against the original
  Quality refined;            // Rf.ply against the original
  uint64_t refined_points = 0;
};

// One quantisation: positions only, through Draco in process, written as PLY and compared.
struct DracoPoint {
  int bits = 0;
  uint64_t bytes = 0;
  double bits_per_point = 0;  // 8 x bytes / points
  Quality quality;
  double encode_seconds = 0;
  double decode_seconds = 0;
  const char* method = "";
};

struct ModelCurves {
  std::vector<PcmPoint> pcm;      // the rates that ran, in kCompactRates order
  std::vector<DracoPoint> draco;  // the bit depths that ran, ascending
};

// The pcm curve; a failed step is counted in `tally`, reported, and skips its rate. With
// `pcm_has_codec` false nothing runs (the caller has said why).
std::vector<PcmPoint> RunPcmCurve(const CodecInput& input, bool pcm_has_codec,
                                  const std::filesystem::path& dir, Tally& tally);

// The Draco curve over kDracoMinBits..kDracoMaxBits for `positions` (the input's).
std::vector<DracoPoint> RunDracoCurve(const CodecInput& input, std::span<const Vec3f> positions,
                                      const std::filesystem::path& dir, Tally& tally);

// Refined D1 against bits per original point (pcm), and D1 against bits per point (Draco): the
// curves of the BD-rate and of "Draco's bits at pcm's D1". Points with an infinite PSNR are left
// out.
std::vector<RdPoint> PcmRefinedCurve(const std::vector<PcmPoint>& pcm);
std::vector<RdPoint> DracoCurve(const std::vector<DracoPoint>& draco);

// Prints both tables of one model, with the targets of each compact rate counted in `tally`:
// at 2, 5 and 10 %, pcm's bits <= 0.5 x Draco's bits at pcm's refined D1; at 10 %, <= 1.2 bits
// per original point.
void PrintModelTables(const CodecInput& input, const ModelCurves& curves, Tally& tally);

}  // namespace pcm::bench
