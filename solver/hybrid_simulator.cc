#include "hytrack/solver/hybrid_simulator.h"

#include <stdexcept>
#include <string>

#include "hytrack/models/validation.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/simulation_run.h"

namespace hytrack {
namespace {

// SwitchingRule::kSmooth blends 2^n modes; more switching functions than this are refused.
constexpr int kMaxSmoothSwitching = 12;

}  // namespace

HybridSimulator::HybridSimulator(const SimulatorOptions& options) : options_(options) {
  ThrowIfInvalid(options_);
}

SimulationResult HybridSimulator::Simulate(const HybridProblem& problem,
                                           ArcObserver* observer) const {
  ThrowIfInvalid(problem);
  std::string error;
  if (!CheckMethodApplies(problem, options_.method, "SimulatorOptions", "method", &error)) {
    throw std::invalid_argument(error);
  }
  const int num_switching = problem.controller->NumSwitchingFunctions();
  if (options_.switching == SwitchingRule::kSmooth && num_switching > kMaxSmoothSwitching) {
    throw std::invalid_argument(
        "SimulatorOptions::switching = smooth. Violated constraint: the law " +
        problem.controller->Name() + " has " + std::to_string(num_switching) +
        " switching functions, at most " + std::to_string(kMaxSmoothSwitching) +
        " can be blended (2^n modes)");
  }
  // A law that tracks extended references gets them built for this run unless they are given.
  const ExtensionRequest* request = problem.controller->ExtendedReferenceRequest();
  HybridProblem extended;
  const HybridProblem* run_problem = &problem;
  if (request != nullptr && problem.extended_reference == nullptr) {
    extended = problem;
    extended.extended_reference = BuildExtendedReference(problem, options_, *request);
    run_problem = &extended;
  }
  SimulationRun run(*run_problem, options_, observer);  // it keeps a reference to the problem
  return run.Run();
}

}  // namespace hytrack
