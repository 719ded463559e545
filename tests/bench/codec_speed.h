// The codec benchmark's speed tables: `pcm encode` and `pcm decode` (the codec's own seconds from
// their --json summaries) against Draco in process, on a dense cloud and on its 10 % compact
// cloud; then `pcm refine --rate 1` from the compact .pcmz against the same from the compact PLY.
// Runs alternate pcm and Draco (and .pcmz and PLY), three of each; the figures are medians.
#pragma once

#include <filesystem>

#include "tests/bench/codec_inputs.h"
#include "tests/bench/codec_tally.h"

namespace pcm::bench {

// Draco's bit depth in the speed tables (the geometry row's too).
inline constexpr int kSpeedDracoBits = 11;

// Prints the tables for `dense` and its `pcm simplify --rate 0.1` cloud, counting in `tally`
// the targets: encode >= 5 M points/s, decode >= 10 M points/s (points in the file, codec time),
// refine from .pcmz no slower than from PLY. Work files go to `dir` and are removed.
void RunSpeedTables(const CodecInput& dense, const std::filesystem::path& dir, Tally& tally);

}  // namespace pcm::bench
