#include "hytrack/scenario/comparison.h"

#include "hytrack/models/validation.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {

TrackingEvaluationOptions EvaluationOptionsFor(const Scenario& scenario, const ControllerSpec& spec,
                                               const TrackingEvaluationOptions& base) {
  TrackingEvaluationOptions options = base;
  if (options.ultimate_window == 0.0) options.ultimate_window = scenario.UltimateWindow();
  options.ideal_implementation = spec.implementation.ideal();
  options.horizon_tolerance = scenario.horizon_tolerance;
  return options;
}

namespace {

// Keeps the arc as the simulator would and asks `keep_going` after every step.
class StoppableRecorder : public ArcObserver {
 public:
  explicit StoppableRecorder(const std::function<bool(double)>& keep_going) : keep_going_(keep_going) {}
  void OnSample(const ArcSample& s) override { arc.samples.push_back(s); }
  void OnEvent(const HybridEvent& e) override { arc.events.push_back(e); }
  bool KeepGoing(double t) override { return keep_going_(t); }
  HybridArc arc;

 private:
  const std::function<bool(double)>& keep_going_;
};

}  // namespace

std::vector<ControllerRun> RunComparison(const Scenario& scenario, const TrackingEvaluationOptions& evaluation,
                                         const std::function<bool(double)>& keep_going) {
  ThrowIfInvalid(scenario);
  const Simulator simulator(scenario.solver);
  const TrackingYardstick yardstick = scenario.Yardstick();
  std::vector<ControllerRun> runs;
  for (const ControllerSpec& spec : scenario.controllers) {
    ControllerRun run;
    run.spec = spec;
    if (keep_going) {
      StoppableRecorder recorder(keep_going);
      run.result = simulator.Simulate(scenario.MakeProblem(spec), &recorder);
      run.result.arc = std::move(recorder.arc);
    } else {
      run.result = simulator.Simulate(scenario.MakeProblem(spec));
    }
    run.evaluation = EvaluateTracking(run.result, yardstick, EvaluationOptionsFor(scenario, spec, evaluation));
    const bool stopped = run.result.status == SimulationStatus::kInterrupted;
    runs.push_back(std::move(run));
    if (stopped) break;
  }
  return runs;
}

}  // namespace hytrack
