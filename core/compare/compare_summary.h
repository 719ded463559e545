// The `pcm compare` report, for people and as JSON: what `pcm compare` prints, and what the
// server's Compare answers with (so both print the same bytes).
//
// JSON: distances appear under "raw" (the clouds' units) and "normalised" (divided by the
// original's bounding-box diagonal). Non-finite numbers are written as null: a PSNR of identical
// clouds (+infinity in CompareReport) and angles that could not be measured.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/compare/compare.h"

namespace pcm {

// `pcm compare --json` prints CompareJson(report).dump(2) and a newline.
nlohmann::json CompareJson(const CompareReport& report);
// Several lines, each indented by two spaces; the thesis's tables in their layout (Table 12 for
// compact mode, Tables 13–14 for refined mode).
std::string CompareText(const CompareReport& report);

}  // namespace pcm
