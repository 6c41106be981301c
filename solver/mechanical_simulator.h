#pragma once

/// @file
/// The hybrid simulator for n-DOF mechanical systems with one unilateral constraint (issue 21):
/// the extended system (6) with a reference copy r and a plant copy x of a MechanicalModel, the
/// impacts of both located as roots of g_N and mapped by Newton's law (ApplyImpactLaw), the
/// zeno_height rule in the normal direction leading into persistent contact with the contact
/// force λ and lift-off where λ falls to zero. On CVODE (Adams or BDF, CvodeIntegrator), or,
/// for an affine model (`linear`) and law (computed-torque PD), by the exact flow
/// (WideAffineFlowIntegrator, with its certified roots): the state is then extended by the time
/// basis z = (1, τ, …, τ⁵) of the reference's current flight, in which the quintic flights and
/// u_ff are linear, so the closed loop is affine and time-invariant between events.
///
/// The law runs continuously or sampled with a zero-order hold (MechanicalImplementation: period,
/// delay, per-input saturation and noise on the sampled state), as ImplementationOptions do for
/// one DOF, with the same clock (SampledInput).
///
/// Rows can be streamed to a MechanicalObserver instead of kept. Not yet carried over from the
/// 1-DOF HybridSimulator: switched laws and sliding motions (they come with issue 22's laws).

#include <string>

#include "hytrack/solver/mechanical_observer.h"
#include "hytrack/solver/mechanical_problem.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// Runs MechanicalProblems; see the file comment for what it covers.
class MechanicalSimulator {
 public:
  /// Uses method, rtol, atol, max_step, min_step, max_steps, max_events, output_dt and
  /// zeno_height. @throws std::invalid_argument when they are not valid.
  explicit MechanicalSimulator(const SimulatorOptions& options = {});

  /// @throws std::invalid_argument when the problem is not valid (before anything runs), or
  ///         method affine does not apply to it (a model or law that is not affine, more than
  ///         16 states).
  /// With an `observer` the rows go to it instead of the result (MechanicalObserver), and it can
  /// stop the run.
  MechanicalResult Simulate(const MechanicalProblem& problem, MechanicalObserver* observer = nullptr) const;

 private:
  SimulatorOptions options_;
};

}  // namespace hytrack
