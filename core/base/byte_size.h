// Sizes as people write them on a command line: "512M", "1G", "65536".
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/base/status.h"

namespace pcm {

// Bytes from a whole number with an optional suffix K, M, G or T (powers of 1024, either case,
// an optional trailing B or iB: "512M", "1GiB", "64k"). INVALID_ARGUMENT naming `what` and the
// text otherwise, or when it overflows 64 bits.
Result<uint64_t> ParseByteSize(std::string_view text, std::string_view what = "size");

// "512 MiB", "1 GiB", "1536 KiB", "100 B": the largest unit that keeps it whole, or one decimal.
std::string FormatByteSize(uint64_t bytes);

}  // namespace pcm
