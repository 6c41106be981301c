#pragma once

#include <string>

#include "compare_command.h"
#include "hytrack/scenario/mechanical_scenario.h"

namespace hytrack::app {

/// Runs an n-DOF scenario (its computed-torque PD) and writes into `options.out`, replaced as a
/// whole: pd.csv (t, j_r, j_x, r_q1…, r_v1…, q1…qn, v1…vn, u1…un, lambda, g_N, e_euclid,
/// contact), pd.events.csv (t, kind, copy, j_r, j_x, value), summary.json (the scenario, the
/// run's status, impacts of both copies and their matching, the contact intervals and the
/// constraint drift) and the figures joints (each coordinate against its reference), gap (g_N of
/// both copies over time) and errors (|x − r| on a log scale), and with options.mat results.mat
/// (MatFileWriter: the struct `pd` with the CSV's columns and the event log). Prints a table
/// like `compare`'s.
/// Returns 0, 3 (the run ended early, its output written) or 4 (output not written).
int RunMechanical(const MechanicalScenario& scenario, const ReportOptions& options, const std::string& command);

}  // namespace hytrack::app
