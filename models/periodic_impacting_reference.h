#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/reference.h"

namespace hytrack {

/// What PeriodicImpactingReference is built from.
struct PeriodicReferenceOptions {
  Eigen::VectorXd q_impact;    ///< q*, on the constraint: |g_N(q*)| ≤ 1e-9
  Eigen::VectorXd v_pre;       ///< v⁻ at the impact, moving into the constraint: W v⁻ < 0
  double period = 1.0;         ///< T [s] between impacts, > 0
  double t0 = 0.0;             ///< the time of the first impact's end of flight: impacts at t0 + k T
  int samples = 4000;          ///< g_N is checked at this many points of (0, T), and refined near its minimum

  /// Sizes n, finite numbers, T > 0, samples ≥ 100.
  bool IsValid(int n, std::string* error) const;
};

/// A periodic impacting reference for a model of n DOF: impacts at
/// q* every T seconds. The post-impact velocity is the impact law's, v⁺ = ApplyImpactLaw(q*, v⁻);
/// each flight goes from (q*, v⁺) at τ = 0 to (q*, v⁻) at τ = T along the quintic per coordinate
/// that meets position, velocity and acceleration at both ends. The end accelerations are those
/// of the unforced model, M⁻¹(−h), so that u_ff = M q̈ + h (the inverse dynamics, B = I)
/// vanishes at the impacts and is bounded. Refused when a flight touches the constraint inside
/// (0, T), naming the time and g_N there; Assumption 1 then holds by construction (no Zeno,
/// bounded, away from the origin of the gap's normal velocity at every impact).
class PeriodicImpactingReference final : public Reference {
 public:
  /// @throws std::invalid_argument for invalid options, q* off the constraint, W v⁻ ≥ 0, or a
  ///         flight that touches the constraint (message names the time and the gap).
  PeriodicImpactingReference(std::shared_ptr<const MechanicalModel> model, const PeriodicReferenceOptions& options);

  int num_dofs() const override { return static_cast<int>(options_.q_impact.size()); }
  /// (q, v) at time t on the flight that contains t (right-continuous: at an impact time the
  /// flight that starts there, with v⁺).
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const override;
  /// (q*, v⁻) at an impact time, else as Evaluate(): the left limit (the row before a jump).
  void EvaluateBefore(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const;
  /// (q, v, q̈) on flight k (from t0 + k T to t0 + (k + 1) T) at time t, extended past its ends
  /// (τ = t − t0 − k T is not wrapped): what an integrator needs near an impact.
  void EvaluateOnFlight(double t, long k, Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const {
    Flight(t - options_.t0 - static_cast<double>(k) * options_.period, q, v, a);
  }
  /// The same (the flights are smooth: one piece).
  void EvaluateOnFlight(double t, long k, int /*piece*/, Eigen::VectorXd* q, Eigen::VectorXd* v,
                        Eigen::VectorXd* a) const override {
    EvaluateOnFlight(t, k, q, v, a);
  }
  /// q̈ at time t.
  Eigen::VectorXd Acceleration(double t) const;
  /// u_ff(t) = M(q) q̈ + h(t, q, v): the input under which the model follows the reference.
  Eigen::VectorXd Feedforward(double t) const;
  void CalcFeedforward(double t, int /*piece*/, Eigen::VectorXd* u) const override { *u = Feedforward(t); }
  /// The end of flight k: t0 + (k + 1) T (flight 0 starts at t0 with the impact there).
  double ImpactTime(long k) const override { return options_.t0 + static_cast<double>(k + 1) * options_.period; }
  /// ⌊(t − t0)/T⌋: the flight that starts at or before t.
  long FlightAt(double t) const override;
  /// The smallest interior local minimum of g_N on a flight and where (τ in (0, T)); +inf when
  /// g_N has none (it rises, then falls).
  double min_gap() const { return min_gap_; }
  double min_gap_time() const { return min_gap_time_; }
  const Eigen::VectorXd& v_post() const { return v_post_; }
  /// The flights' quintics: q(τ) = Σ_k c_k τ^k with c_k the k-th column (n × 6), the same on
  /// every flight.
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }
  const PeriodicReferenceOptions& options() const { return options_; }
  std::string Describe() const override;

 private:
  // Position, velocity, acceleration of the quintic flight at τ ∈ [0, T].
  void Flight(double tau, Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const;
  double Tau(double t) const;

  std::shared_ptr<const MechanicalModel> model_;
  PeriodicReferenceOptions options_;
  Eigen::VectorXd v_post_;
  Eigen::MatrixXd coefficients_;  // n × 6: q(τ) = Σ c_k τ^k
  double min_gap_ = 0.0, min_gap_time_ = 0.0;
};

}  // namespace hytrack
