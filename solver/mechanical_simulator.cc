#include "hytrack/solver/mechanical_simulator.h"

#include <stdexcept>
#include <string>

#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/solver/mechanical_run.h"
#include "hytrack/solver/reference_time_basis.h"

namespace hytrack {

MechanicalSimulator::MechanicalSimulator(const SimulatorOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
}

MechanicalResult MechanicalSimulator::Simulate(const MechanicalProblem& p, MechanicalObserver* observer) const {
  std::string error;
  if (!p.IsValid(&error)) throw std::invalid_argument(error);
  if (options_.method == IntegrationMethod::kAffine) {
    const int n = p.model->num_dofs();
    const bool integrated = p.reference_source == ReferenceSource::kIntegrated;
    const bool basis = p.NeedsReferenceTimeBasis();  // which the generated reference has
    const int states = (integrated ? 4 : 2) * n + (basis ? ReferenceTimeBasis::kSize : 0);
    std::string why;
    if (!p.model->IsAffine()) why = "an affine model (linear); " + p.model->Describe() + " is not";
    else if (basis && dynamic_cast<const PeriodicImpactingReference*>(p.reference.get()) == nullptr) {
      why = "the generated reference (polynomial flights), or the integrated reference under a feedforward "
            "constant on its pieces; " + p.reference->Describe() + " is neither";
    }
    else if (!p.law->IsAffine()) why = "a law affine in the state; '" + p.law->Name() + "' is not declared affine";
    else if (states > 16) {
      why = "at most 16 states: " + std::to_string(states) + " here (" + std::to_string(n) +
            " DOF" + (basis ? ", the time basis of 6" : "") + (integrated ? ", the integrated reference" : "") + ")";
    }
    if (!why.empty()) throw std::invalid_argument("SimulatorOptions::method = affine. Violated constraint: " + why + " (use adams or bdf).");
  }
  MechanicalResult out;
  MechanicalRun run(p, options_, &out, observer);
  run.Execute();
  return out;
}

}  // namespace hytrack
