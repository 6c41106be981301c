#pragma once

#include <functional>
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
/// options, and evaluates each with the plant's ε and scenario.evaluation_P. The arcs are kept
/// in memory. `keep_going(t)`, when given, is asked after every integrator step
/// (ArcObserver::KeepGoing); false ends that run with SimulationStatus::kInterrupted, and the
/// runs so far are returned.
/// @throws std::invalid_argument when the scenario is not valid.
std::vector<ControllerRun> RunComparison(const Scenario& scenario,
                                         const TrackingEvaluationOptions& evaluation = {},
                                         const std::function<bool(double t)>& keep_going = {});

}  // namespace hytrack
