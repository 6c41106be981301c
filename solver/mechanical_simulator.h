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
/// Not yet carried over from the 1-DOF HybridSimulator: switched laws and sliding motions, the
/// streamed observers; those still run through HybridSimulator.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/solver/hybrid_arc.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulation_result.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// How the law is implemented on the rig, the n-DOF form of ImplementationOptions: sampled with a
/// zero-order hold, delayed, saturated per input, reading a noisy state. The default is the
/// continuous, exact, unbounded law.
struct MechanicalImplementation {
  /// h [s]: the law runs at t_k = t0 + k·h and its input is held until the next update; 0 means
  /// continuous. ≥ 0.
  double sample_period = 0.0;
  /// d [s]: u_k computed at t_k acts on [t_k + d, t_{k+1} + d); u = 0 before the first update.
  /// In [0, h].
  double delay = 0.0;
  /// |u_i| ≤ u_max_i for each input, after the law (the contact force and lift-off see the
  /// saturated u); empty: unbounded. num_inputs() entries, each > 0 (+inf: that input unbounded).
  Eigen::VectorXd u_max;
  /// Standard deviations of independent Gaussian noise on the sampled (q1…qn, v1…vn), 2n
  /// entries ≥ 0; empty: none. Only with h > 0.
  Eigen::VectorXd noise_std;
  /// The seed of the noise.
  std::uint64_t seed = 0;

  bool sampled() const { return sample_period > 0.0; }
  bool saturated() const { return u_max.size() > 0; }
  /// False with "MechanicalImplementation::field = value. Violated constraint: rule." for a
  /// model of n DOF and `num_inputs` inputs.
  bool IsValid(int n, int num_inputs, std::string* error) const;
};

/// One n-DOF closed-loop run.
struct MechanicalProblem {
  std::shared_ptr<const MechanicalModel> model;
  /// The reference: its closed form (kClosedForm) or the reference copy integrated from its
  /// start under its u_ff (kIntegrated), as in (6).
  std::shared_ptr<const PeriodicImpactingReference> reference;
  ReferenceSource reference_source = ReferenceSource::kClosedForm;
  std::shared_ptr<const MechanicalTrackingLaw> law;
  Eigen::VectorXd q0, v0;  ///< the plant's initial state, g_N(q0) ≥ 0
  double t0 = 0.0;
  double t_end = 10.0;
  /// α [1/s] of the contact phase's constraint stabilisation γ̇ = −2αγ − α² g_N (Baumgarte):
  /// drift of g_N and γ = W v decays with e^{−αt}; ≥ 0.
  double contact_stabilization = 10.0;
  /// Sampled data, delay, saturation, noise (default: the continuous law).
  MechanicalImplementation implementation;

  /// Model, reference, law given; q0, v0 of length n and finite; g_N(q0) ≥ 0 (not inside the
  /// constraint); t_end > t0; M(q0) symmetric positive definite; the implementation valid.
  /// Messages name the field.
  bool IsValid(std::string* error) const;
};

/// One row of an n-DOF arc.
struct MechanicalSample {
  double t = 0.0;
  int j_r = 0, j_x = 0;  ///< jump counters after this row's events
  Eigen::VectorXd r_q, r_v, x_q, x_v, u;
  double lambda = 0.0;   ///< contact force on the plant (0 off contact)
  double gap = 0.0;      ///< g_N(x_q)
  bool contact = false;  ///< the plant is in persistent contact
};

/// One event of an n-DOF run.
struct MechanicalEvent {
  double t = 0.0;
  EventKind kind = EventKind::kImpact;
  EventCopy copy = EventCopy::kNone;
  int j_r = 0, j_x = 0;  ///< after the event
  double value = 0.0;    ///< impact: the normal velocity before it; stick: γ⁺ that the rule ended
};

/// What an n-DOF run computed, usable when it failed half-way (status and message say why).
struct MechanicalResult {
  std::vector<MechanicalSample> samples;
  std::vector<MechanicalEvent> events;
  SimulationStatus status = SimulationStatus::kReachedEnd;
  std::string message;
  double end_time = 0.0;
  SimulationStatistics stats;
  /// max_i |u_i| the law asked for before saturation: at every integrator return (continuous)
  /// or at every sample (sampled).
  double u_requested_max = 0.0;
  /// The fraction of [t0, end_time] on which some input was saturated.
  double saturated_fraction = 0.0;
  double contact_gap_drift = 0.0;       ///< max |g_N| over rows in contact [m]
  double contact_velocity_drift = 0.0;  ///< max |W v| over rows in contact [m/s]

  bool ReachedEnd() const { return status == SimulationStatus::kReachedEnd; }
  /// The impact times of one copy (kReference or kPlant; simultaneous impacts count for both).
  std::vector<double> ImpactTimes(EventCopy copy) const;
};

/// Runs MechanicalProblems; see the file comment for what it covers.
class MechanicalSimulator {
 public:
  /// Uses method, rtol, atol, max_step, min_step, max_steps, max_events, output_dt and
  /// zeno_height. @throws std::invalid_argument when they are not valid.
  explicit MechanicalSimulator(const SimulatorOptions& options = {});

  /// @throws std::invalid_argument when the problem is not valid (before anything runs), or
  ///         method affine does not apply to it (a model or law that is not affine, more than
  ///         16 states).
  MechanicalResult Simulate(const MechanicalProblem& problem) const;

 private:
  SimulatorOptions options_;
};

}  // namespace hytrack
