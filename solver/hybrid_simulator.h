#pragma once

#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulation_result.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// Integrates the closed-loop extended system (6) and records its hybrid arc. The flow between
/// events is integrated by SUNDIALS CVODE (IntegrationMethod::kAdams, kBdf) or, for models that
/// are affine between events, by their exact flow (kAffine, AffineFlowIntegrator); everything
/// below holds for both.
///
/// State: q = (r1, r2, x1, x2) with an integrated reference, or x = (x1, x2) when the reference is
/// a closed form. Each segment runs with a frozen hybrid mode: the controller's mode, the
/// pieces of the force and feedforward, and whether the plant is stuck. A segment ends at
///  - a root of r1 or x1 with CVodeSetRootDirection = decreasing (an impact, x ∈ D): the jump
///    maps (6b) and/or (6c) are applied, both if both roots fired in the same return;
///  - a root of a watched switching function of the controller (either direction): the mode is
///    re-selected with the fired function taking the sign it crossed to;
///  - a root of f(t, 0) + u turning positive while the plant is stuck: lift-off;
///  - a stop time (CVodeSetStopTime): a time breakpoint of the force or feedforward, an impact
///    of a closed-form reference, or t_end.
///  - a root of an exit function while sliding (α reached 0 or 1), see below;
///  - an extremum of a root function where it has crossed zero since the previous return: a
///    root that a step-end sign check missed (SegmentEventSet::CertifyExtremum);
/// It then restarts the integrator (CVodeReInit). Roots that are exactly zero at a restart are
/// inactive until they move away from zero (CVODE's rule), so a copy leaving the constraint after
/// its jump does not fire again; a switching function that is exactly zero at a restart takes the
/// sign it has just after the restart along the flow, and is reported to the integrator as
/// ±DBL_MIN with the segment's sign, so that a crossing straight back (sliding) is seen.
///
/// Sliding motions (SwitchingRule::kFilippov, solver/sliding_motion.h): at a switching root whose
/// two neighbouring fields both point into the surface the run continues on it with Utkin's
/// equivalent control until α reaches 0 or 1, an impact, a breakpoint after which the surface no
/// longer attracts, or a change of the law's partition. Under kAffine sliding segments are
/// integrated by CVODE Adams.
///
/// Where the rules live: ClosedLoopModel (the flow in a segment's frozen phase), SegmentEventSet
/// (its root functions and their companions), solver/contact_phase.h (accumulation, λ of (2)),
/// solver/sliding_motion.h; this class runs the loop and applies what happens at each event.
///
/// @throws std::invalid_argument from Simulate() also when the method is kAffine and the problem
/// is not affine (HybridProblem::IsAffine()).
///
/// Impact accumulation (Zeno) of the plant: see SimulatorOptions::zeno_height. The plant then rests
/// at x = (0, 0) with contact force λ = max(0, −(f + u)) of (2) until f + u turns positive.
/// Accumulation of the reference's impacts, or the reference at the origin, ends the run with
/// kReferenceViolatesAssumption1.
class HybridSimulator {
 public:
  /// @throws std::invalid_argument when `options` is not valid.
  explicit HybridSimulator(const SimulatorOptions& options = SimulatorOptions());

  /// Runs `problem`. Failures during the run are reported in the result's status, never thrown;
  /// the arc then holds everything computed before the failure. With an `observer` the rows and
  /// events go to it as they are computed instead of into the result's arc, and it may end the
  /// run early (SimulationStatus::kInterrupted); memory then stays flat in the horizon.
  /// @throws std::invalid_argument when `problem` is not valid.
  SimulationResult Simulate(const HybridProblem& problem, ArcObserver* observer = nullptr) const;

  const SimulatorOptions& options() const { return options_; }

 private:
  SimulatorOptions options_;
};

}  // namespace hytrack
