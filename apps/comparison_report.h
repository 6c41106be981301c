#pragma once

/// @file
/// The public output schema of `hytrack compare` / `simulate`, for every model: summary.json,
/// one CSV and one event log per law, and the printed table. Documented in the README ("Output
/// schema"); its version is kSchemaVersion.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// summary.json's schema_version.
inline constexpr int kSchemaVersion = 2;

/// The columns of one run's CSV and event log: n coordinates, m inputs, and whether the run has
/// a reference (without one the reference's columns, j_r and the tracking errors are left out).
struct ArcLayout {
  int n = 1;
  int m = 1;
  bool reference = true;
  static ArcLayout Of(const Scenario& scenario);
};

/// The CSV header: t,j_r,j_x,r_q1…,r_v1…,q1…,v1…,u1…,lambda,g_N,contact,mode,e_euclid,d_eps,V.
std::string ArcCsvHeader(const ArcLayout& layout);
/// The event log's header: t,kind,copy,j_r,j_x,mode_before,mode_after, both copies before
/// (r_q1_pre…, q1_pre…, …) and after (…_post), value, reason.
std::string EventCsvHeader(const ArcLayout& layout);

/// Every parameter of the scenario.
nlohmann::json ScenarioJson(const Scenario& scenario);

/// One law's entry of summary.json; `scenario` gives Theorem 2's conditions.
nlohmann::json ControllerJson(const Scenario& scenario, const ControllerRun& run);

/// summary.json: {"schema_version", "scenario", "controllers": [...]}.
nlohmann::json SummaryJson(const Scenario& scenario, const std::vector<ControllerRun>& runs);

/// One row of <law>.csv (ArcCsvHeader), with a newline. The file (ArcStreamWriter) has the grid
/// rows, the rows just before and after every jump, and the last point reached when it is not on
/// the grid.
std::string ArcCsvRow(const ArcSample& sample, const RowMeasures& measures, const ArcLayout& layout);

/// One row of <law>.events.csv (EventCsvHeader), with a newline.
std::string EventCsvRow(const HybridEvent& event, const ArcLayout& layout);

/// The comparison table and one sentence per law.
std::string ComparisonTable(const std::vector<ControllerRun>& runs);

/// "t in [0, 30], x(0) = (2, 10), reference integrated, adams rtol = 1e-10, atol = 1e-10": the
/// line above the table.
std::string ScenarioLine(const Scenario& scenario);

}  // namespace hytrack::app
