#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace warpslice::cli {

/// A log-log scatter of time per frame against displacement error, one colour per model, from
/// the report `warpslice compare --json` prints.
std::string speed_error_svg(const nlohmann::json& report);

}  // namespace warpslice::cli
