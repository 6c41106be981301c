#pragma once

#include <string>
#include <vector>

#include "hytrack/solver/hybrid_arc.h"

namespace hytrack {

/// How a run ended; every status but kReachedEnd ends early, with the arc kept.
enum class SimulationStatus {
  kReachedEnd,                     ///< integrated up to t_end
  kReferenceViolatesAssumption1,   ///< the reference accumulated impacts or reached the origin
  kChattering,                     ///< too many mode switches without time progress
  kEventLimit,                     ///< SimulatorOptions::max_events exceeded
  kSolverFailure,                  ///< CVODE failed; the message carries its flag name
  kModelFailure,                   ///< the model, reference or law threw or gave NaN
  kInterrupted,                    ///< ArcObserver::KeepGoing() asked to stop (e.g. SIGINT)
};

/// "reached_end", "chattering", … as in summary.json and sweep.csv.
std::string ToString(SimulationStatus status);

/// Solver work, summed over all CVODE segments.
struct SimulationStatistics {
  long steps = 0;
  long rhs_evals = 0;       ///< right-hand side evaluations, including for Jacobians
  long root_evals = 0;      ///< root-function evaluations
  long restarts = 0;        ///< CVodeReInit calls
  /// Roots that a step-end sign check missed (the function crossed zero twice inside a step),
  /// found at an extremum (SimulatorOptions::certify_roots).
  long certified_roots = 0;
  /// Affine steps whose root functions could not all be decided within the piece budget and
  /// were sampled instead (AffineFlowIntegrator): 0 means every sign was decided.
  long sampled_steps = 0;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
  double wall_seconds = 0.0;
};

/// Everything one run produced. Usable, and says so, even when the run stopped early: the arc
/// holds what was computed up to `end_time`.
struct SimulationResult {
  SimulationStatus status = SimulationStatus::kReachedEnd;
  std::string message;  ///< why the run ended, with the time and state where relevant
  double end_time = 0.0;
  /// The horizon asked for, [HybridProblem::t0, HybridProblem::t_end] [s].
  double start_time = 0.0;
  double requested_end = 0.0;
  /// The jump counters at the end: impacts of the reference and of the plant (j_r, j_x).
  int reference_jumps = 0;
  int plant_jumps = 0;
  /// Mode switches (EventKind::kModeSwitch), counted also when the arc went to an ArcObserver.
  long mode_switches = 0;
  /// The rows and the event log; empty when the run was given an ArcObserver (which got them).
  HybridArc arc;
  SimulationStatistics stats;
  /// With an integrated reference and a closed form available: the largest |t_k − t_k^closed|
  /// over the reference's impacts (its phase drift) [s]; negative when not measured.
  double reference_impact_drift = -1.0;
  /// max_i |u_i| the law asked for before saturation: at every sample when sampled, else at
  /// every integrator return (step ends and events).
  double u_requested_max = 0.0;
  /// The fraction of [t0, end_time] during which some input was saturated: exact for a sampled
  /// law (per hold interval), else from the state at each integrator return over its step.
  double saturated_fraction = 0.0;
  /// The drift of persistent contact: max |g_N| [q's unit] and max |W v| over the rows and
  /// integrator returns in contact (0 when the plant never rested on the constraint).
  double contact_gap_drift = 0.0;
  double contact_velocity_drift = 0.0;

  bool ReachedEnd() const { return status == SimulationStatus::kReachedEnd; }
  /// The impact times of one copy (kReference or kPlant; simultaneous impacts count for both),
  /// from the arc's event log.
  std::vector<double> ImpactTimes(EventCopy copy) const;
  /// One line: status, end time, impacts, steps.
  std::string BriefReport() const;
};

}  // namespace hytrack
