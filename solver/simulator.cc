#include "hytrack/solver/simulator.h"

#include <stdexcept>

#include "hytrack/models/validation.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/hybrid_run.h"

namespace hytrack {

Simulator::Simulator(const SimulatorOptions& options) : options_(options) { ThrowIfInvalid(options_); }

SimulationResult Simulator::Simulate(const HybridProblem& problem, ArcObserver* observer) const {
  ThrowIfInvalid(problem);
  std::string error;
  if (!CheckMethodApplies(problem, options_.method, "SimulatorOptions", "method", &error)) {
    throw std::invalid_argument(error);
  }
  const HybridProblem* run = &problem;
  HybridProblem extended;
  const ExtensionRequest* request = problem.law ? problem.law->ExtendedReferenceRequest() : nullptr;
  if (request != nullptr && !problem.extended_reference && problem.reference) {
    extended = problem;
    extended.extended_reference = BuildExtendedReference(problem, options_, *request);
    run = &extended;
  }
  const MechanicalModel& model = *problem.model;
  if (model.num_dofs() == 1 && model.num_inputs() == 1) return HybridRun<1>(*run, options_, observer).Run();
  return HybridRun<Eigen::Dynamic>(*run, options_, observer).Run();
}

}  // namespace hytrack
