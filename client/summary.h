// The simplify summary, for people and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/simplify_job.h"
#include "core/text/grouped.h"

namespace pcm::client {

nlohmann::json SummaryJson(const SimplifyJobSummary& summary);
std::string SummaryText(const SimplifyJobSummary& summary);

// The summaries' line on outliers set aside (core/tiles/outlier_fence.h); "" for none.
std::string OutlierLine(uint64_t outliers);

}  // namespace pcm::client
