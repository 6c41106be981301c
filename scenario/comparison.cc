#include "hytrack/scenario/comparison.h"

#include "hytrack/models/validation.h"
#include "hytrack/solver/hybrid_simulator.h"

namespace hytrack {

TrackingEvaluationOptions EvaluationOptionsFor(const Scenario& scenario, const ControllerSpec& spec,
                                               const TrackingEvaluationOptions& base) {
  TrackingEvaluationOptions options = base;
  if (options.ultimate_window == 0.0) options.ultimate_window = scenario.UltimateWindow();
  options.ideal_implementation = spec.implementation.ideal();
  return options;
}

std::vector<ControllerRun> RunComparison(const Scenario& scenario,
                                         const TrackingEvaluationOptions& evaluation) {
  ThrowIfInvalid(scenario);
  const HybridSimulator simulator(scenario.solver);
  std::vector<ControllerRun> runs;
  for (const ControllerSpec& spec : scenario.controllers) {
    ControllerRun run;
    run.spec = spec;
    run.result = simulator.Simulate(scenario.MakeProblem(spec));
    run.evaluation = EvaluateTracking(run.result, scenario.plant->restitution(),
                                      scenario.evaluation_P, EvaluationOptionsFor(scenario, spec, evaluation));
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace hytrack
