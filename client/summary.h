// The simplify summary, for people and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/simplify_job.h"

namespace pcm::client {

// 1234567 -> "1,234,567"
std::string Grouped(uint64_t v);

nlohmann::json SummaryJson(const SimplifyJobSummary& summary);
std::string SummaryText(const SimplifyJobSummary& summary);

}  // namespace pcm::client
