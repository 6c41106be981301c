#pragma once

/// @file
/// The public output schema of `hytrack compare` / `simulate`: summary.json, one CSV per
/// controller, and the printed table. Documented in the README ("Output schema").

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// The CSV header, exactly.
inline constexpr const char* kArcCsvHeader = "t,j_r,j_x,r1,r2,x1,x2,u,mode,e_euclid,d_eps,V";
/// The event log's header (<controller>.events.csv): the state (r1, r2, x1, x2) before and
/// after, `value` as in EventKind, `reason` of a sliding motion's end.
inline constexpr const char* kEventCsvHeader =
    "t,kind,copy,j_r,j_x,mode_before,mode_after,r1_pre,r2_pre,x1_pre,x2_pre,r1_post,r2_post,"
    "x1_post,x2_post,value,reason";

/// Every parameter of the scenario.
nlohmann::json ScenarioJson(const Scenario& scenario);

/// One controller's entry of summary.json.
nlohmann::json ControllerJson(const ControllerRun& run);

/// summary.json: {"schema_version", "scenario", "controllers": [...]}.
nlohmann::json SummaryJson(const Scenario& scenario, const std::vector<ControllerRun>& runs);

/// One row of <controller>.csv (kArcCsvHeader), with a newline. The file (ArcStreamWriter) has
/// the grid rows, the rows just before and after every jump, and the last point reached when it
/// is not on the grid.
std::string ArcCsvRow(const ArcSample& sample, const RowMeasures& measures);

/// One row of <controller>.events.csv (kEventCsvHeader), with a newline.
std::string EventCsvRow(const HybridEvent& event);

/// The comparison table and one sentence per controller.
std::string ComparisonTable(const std::vector<ControllerRun>& runs);

}  // namespace hytrack::app
