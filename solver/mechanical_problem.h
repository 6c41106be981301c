#pragma once

/// @file
/// An n-DOF closed-loop run's input (MechanicalProblem, with its MechanicalImplementation) and
/// output (MechanicalResult: rows, events, status); MechanicalSimulator runs it.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/mechanical_reference.h"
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
  /// start under its u_ff (kIntegrated), as in (6). Method affine needs the generated
  /// PeriodicImpactingReference (its flights are polynomials in t).
  std::shared_ptr<const MechanicalReference> reference;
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
  /// Under method affine, whether the reference enters through ReferenceTimeBasis (its flights
  /// as polynomials in the time since the flight began): the closed form, or the integrated copy
  /// under a u_ff that varies within a piece. The integrated copy under a u_ff constant on its
  /// pieces (the paper's (14)) is affine as it stands.
  bool NeedsReferenceTimeBasis() const {
    return !(reference_source == ReferenceSource::kIntegrated && reference->FeedforwardConstantOnPieces());
  }
};

/// One row of an n-DOF arc.
struct MechanicalSample {
  double t = 0.0;
  int j_r = 0, j_x = 0;  ///< jump counters after this row's events
  Eigen::VectorXd r_q, r_v, x_q, x_v, u;
  double lambda = 0.0;   ///< contact force on the plant (0 off contact)
  double gap = 0.0;      ///< g_N(x_q)
  bool contact = false;  ///< the plant is in persistent contact
  int mode = 0;          ///< the law's mode (0 for a law of one mode; 0, 1, 2 = a, b, c for (12))
  /// The law's Lyapunov function in that mode (Theorem 2's V), NaN for a law without one (PD).
  double lyapunov = std::numeric_limits<double>::quiet_NaN();

  /// |x − r| over the stacked (q, v): the Euclidean error, as e_euclid of the 1-DOF arc.
  double EuclideanError() const { return std::sqrt((x_q - r_q).squaredNorm() + (x_v - r_v).squaredNorm()); }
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
  /// Theorem 2's V along the run (a law with one): the largest rise (V_k − V_{k−1}) / V(t0)
  /// between consecutive rows of the flow, and across the rows of one time (a jump, a mode
  /// switch). Relative to V(t0), because the solver's noise in V is absolute. NaN without V or
  /// rows to compare; ≤ 0 up to solver noise when V never rises.
  double lyapunov_rise_flow = std::numeric_limits<double>::quiet_NaN();
  double lyapunov_rise_jump = std::numeric_limits<double>::quiet_NaN();
  double contact_gap_drift = 0.0;       ///< max |g_N| over rows in contact [m]
  double contact_velocity_drift = 0.0;  ///< max |W v| over rows in contact [m/s]

  bool ReachedEnd() const { return status == SimulationStatus::kReachedEnd; }
  /// The impact times of one copy (kReference or kPlant; simultaneous impacts count for both).
  std::vector<double> ImpactTimes(EventCopy copy) const;
};

}  // namespace hytrack
