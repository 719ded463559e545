// The simplify summary, for people and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "client/grouped.h"

#include "core/pipeline/simplify_job.h"

namespace pcm::client {

nlohmann::json SummaryJson(const SimplifyJobSummary& summary);
std::string SummaryText(const SimplifyJobSummary& summary);

}  // namespace pcm::client
