#pragma once

/// @file
/// The hybrid simulator for n-DOF mechanical systems with one unilateral constraint (issue 21):
/// the extended system (6) with a reference copy r and a plant copy x of a MechanicalModel, the
/// impacts of both located as roots of g_N and mapped by Newton's law (ApplyImpactLaw), the
/// zeno_height rule in the normal direction leading into persistent contact with the contact
/// force λ and lift-off where λ falls to zero. On CVODE (Adams or BDF, CvodeIntegrator), or,
/// for an affine model (`linear`, or the 1-DOF plant under a force affine on its pieces)
/// and a law declared affine in the state (computed-torque PD; the 1-DOF PD, [11] and (12), affine
/// in each mode), by the exact flow (WideAffineFlowIntegrator, or AffineFlowIntegrator on the four
/// states of one DOF, with their certified roots). With the generated reference the state is
/// then extended by the time basis z = (1, τ, …, τ⁵) of the reference's current flight, in which
/// the quintic flights and u_ff are linear, so the closed loop is affine and time-invariant
/// between events; the integrated reference under a u_ff constant on its pieces ((14)) needs no
/// basis.
///
/// The law runs continuously or sampled with a zero-order hold (MechanicalImplementation: period,
/// delay, per-input saturation and noise on the sampled state), as ImplementationOptions do for
/// one DOF, with the same clock (SampledInput). Switched laws (MechanicalTrackingLaw's modes,
/// OneDofTrackingLaw for every 1-DOF law) switch on their surfaces and slide on them (Filippov),
/// as in HybridSimulator.
///
/// Rows can be streamed to a MechanicalObserver instead of kept.
///
/// For n = 1 this loop and HybridSimulator, the fixed-size loop the 1-DOF scenarios run on, give
/// the same impacts, switches and rows, to 1e-9 (to 1e-6 for the switched laws with the
/// integrated reference, whose impact times are open-loop unstable), under Adams and the exact
/// flow (test/mechanical_simulator_one_dof_test.cc); HybridSimulator is 2.4–3.6× faster there.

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
