#pragma once

/// @file
/// The hybrid simulator: integrates the closed-loop extended system (6) of any model and law
/// and records its hybrid arc.

#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulation_result.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// Integrates the closed-loop extended system (6) and records its hybrid arc, for a model of any
/// n with one unilateral constraint g_N(q) ≥ 0. The flow between events is integrated by
/// SUNDIALS CVODE (IntegrationMethod::kAdams, kBdf) or, for models that are affine between
/// events, by their exact flow (kAffine, AffineFlowIntegrator); everything below holds for both.
///
/// State: (r_q, r_v, q, v) with an integrated reference, (q, v) when the reference is a closed
/// form or there is none, and under kAffine the reference's time basis after them when it needs
/// one (HybridProblem::NeedsReferenceTimeBasis). Each segment runs with a frozen hybrid mode:
/// the law's mode, the pieces of the model, the reference and the law, and whether the plant is
/// in persistent contact. A segment ends at
///  - a root of g_N(r_q) or g_N(q), decreasing (an impact): Newton's law (6b) and/or (6c)
///    v⁺ = v⁻ − (1 + ε) M⁻¹Wᵀ(W M⁻¹Wᵀ)⁻¹ W v⁻ is applied, both if both roots fired in the same
///    return, and the copy is put on the constraint along M⁻¹Wᵀ;
///  - a root of a watched switching function of the law (either direction): the mode is
///    re-selected with the fired function taking the sign it crossed to;
///  - a root of the contact force λ, decreasing, in persistent contact: lift-off;
///  - a stop time: a breakpoint of the model (a 1-DOF force's), the reference (its
///    feedforward's) or the law, an impact of a closed-form reference, a sample or delayed
///    update of a sampled law, a detection of reference spreading, or t_end;
///  - a root of an exit function while sliding (α reached 0 or 1), see below;
///  - an extremum of a root function where it has crossed zero since the previous return: a
///    root that a step-end sign check missed (certify_roots);
/// It then restarts the integrator. Roots that are exactly zero at a restart are inactive until
/// they move away from zero (CVODE's rule), so a copy leaving the constraint after its jump does
/// not fire again; a switching function that is exactly zero at a restart takes the sign it has
/// just after the restart along the flow, and is reported to the integrator as ±DBL_MIN with
/// the segment's sign, so that a crossing straight back (sliding) is seen.
///
/// Impact accumulation (Zeno) of the plant: see SimulatorOptions::zeno_height; the rule is in
/// the normal direction (γ⁺ = W v⁺, γ̇ of the free flow). The plant then rests on the
/// constraint in persistent contact, with the contact force
/// λ = −(W M⁻¹(B u − h) + Ẇ v)/(W M⁻¹Wᵀ) (for the 1-DOF plant the paper's (2), −(f + u)) and
/// the constraint stabilised (HybridProblem::contact_stabilization), until λ falls to zero.
/// Accumulation of the reference's impacts, or a reference at rest on the constraint, ends the
/// run with kReferenceViolatesAssumption1.
///
/// Sliding motions (SwitchingRule::kFilippov, solver/sliding_motion.h): at a switching root whose
/// two neighbouring fields both point into the surface the run continues on it with Utkin's
/// equivalent control until α reaches 0 or 1, an impact, a breakpoint after which the surface no
/// longer attracts, or a change of the law's partition. Under kAffine sliding segments are
/// carried by the sliding field's series, or by CVODE Adams when the surface is not quadratic.
///
/// Without a reference the plant runs alone: there is no reference copy and no j_r, and the law
/// (TrackingLaw::NeedsReference() false) reads NaN for r_q, r_v and r_a.
///
/// A model of one degree of freedom and one input runs on the loop instantiated for n = 1,
/// whose vectors are scalars; any other on the same loop with its sizes at run time.
class Simulator {
 public:
  /// @throws std::invalid_argument when `options` is not valid.
  explicit Simulator(const SimulatorOptions& options = SimulatorOptions());

  /// Runs `problem`. Failures during the run are reported in the result's status, never thrown;
  /// the arc then holds everything computed before the failure. With an `observer` the rows and
  /// events go to it as they are computed instead of into the result's arc, and it may end the
  /// run early (SimulationStatus::kInterrupted); memory then stays flat in the horizon.
  /// @throws std::invalid_argument when `problem` is not valid, or when the method is kAffine
  ///         and the problem is not affine (HybridProblem::IsAffine()).
  SimulationResult Simulate(const HybridProblem& problem, ArcObserver* observer = nullptr) const;

  const SimulatorOptions& options() const { return options_; }

 private:
  SimulatorOptions options_;
};

}  // namespace hytrack
