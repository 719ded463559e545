// The refine summary, for people and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/refine_job.h"

namespace pcm::client {

nlohmann::json RefineJson(const RefineJobSummary& summary);
std::string RefineText(const RefineJobSummary& summary);

}  // namespace pcm::client
