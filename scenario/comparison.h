#pragma once

#include <vector>

#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/solver/simulation_result.h"

namespace hytrack {

/// One controller's run of a scenario and its evaluation.
struct ControllerRun {
  ControllerSpec spec;
  SimulationResult result;
  TrackingEvaluation evaluation;
};

/// How `spec`'s run of `scenario` is judged: `base` with the scenario's ultimate window (when
/// base leaves it 0) and whether the law's implementation is ideal.
TrackingEvaluationOptions EvaluationOptionsFor(const Scenario& scenario, const ControllerSpec& spec,
                                               const TrackingEvaluationOptions& base = {});

/// Runs every controller of `scenario` on the same plant, reference, initial state and solver
/// options, and evaluates each with the plant's ε and scenario.evaluation_P.
/// @throws std::invalid_argument when the scenario is not valid.
std::vector<ControllerRun> RunComparison(const Scenario& scenario,
                                         const TrackingEvaluationOptions& evaluation = {});

}  // namespace hytrack
