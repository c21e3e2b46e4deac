#pragma once
// JSON and table output shared by the subcommands.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hexmag/quality.h"
#include "hexmag/status.h"
#include "hexmag/surface_check.h"

namespace hexmag::cli {

nlohmann::json to_json(const QualityReport& r);
nlohmann::json to_json(const SurfaceReport& r);
nlohmann::json to_json(const std::vector<StageStats>& stages);

/// Write JSON (indented) to a file; error names the file.
Status write_json(const std::string& path, const nlohmann::json& j);

/// One table of every stage: time, figures, then the warnings.
std::string format_stage_table(const std::vector<StageStats>& stages);

/// Seconds since t0 on a steady clock, for StageStats.
double seconds_since(double t0);
double now_seconds();

}  // namespace hexmag::cli
