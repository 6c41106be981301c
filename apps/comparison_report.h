#pragma once

/// @file
/// The public output schema of `hytrack compare` / `simulate`: summary.json, one CSV per
/// controller, and the printed table. Documented in the README ("Output schema").

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// The CSV header, exactly.
inline constexpr const char* kArcCsvHeader = "t,j_r,j_x,r1,r2,x1,x2,u,mode,e_euclid,d_eps,V";

/// Every parameter of the scenario.
nlohmann::json ScenarioJson(const Scenario& scenario);

/// One controller's entry of summary.json.
nlohmann::json ControllerJson(const ControllerRun& run);

/// summary.json: {"schema_version", "scenario", "controllers": [...]}.
nlohmann::json SummaryJson(const Scenario& scenario, const std::vector<ControllerRun>& runs);

/// The arc of one run as CSV: grid rows, the rows just before and after every jump, and the
/// last point reached when it is not on the grid.
std::string ArcCsv(const ControllerRun& run);

/// The comparison table and one sentence per controller.
std::string ComparisonTable(const std::vector<ControllerRun>& runs);

}  // namespace hytrack::app
