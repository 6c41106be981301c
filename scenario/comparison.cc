#include "hytrack/scenario/comparison.h"

#include "hytrack/models/validation.h"
#include "hytrack/solver/hybrid_simulator.h"

namespace hytrack {

std::vector<ControllerRun> RunComparison(const Scenario& scenario,
                                         const TrackingEvaluationOptions& evaluation) {
  ThrowIfInvalid(scenario);
  const HybridSimulator simulator(scenario.solver);
  TrackingEvaluationOptions options = evaluation;
  if (options.ultimate_window == 0.0) options.ultimate_window = scenario.UltimateWindow();
  std::vector<ControllerRun> runs;
  for (const ControllerSpec& spec : scenario.controllers) {
    ControllerRun run;
    run.spec = spec;
    run.result = simulator.Simulate(scenario.MakeProblem(spec));
    TrackingEvaluationOptions own = options;
    own.ideal_implementation = spec.implementation.ideal();
    run.evaluation =
        EvaluateTracking(run.result, scenario.plant->restitution(), scenario.evaluation_P, own);
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace hytrack
