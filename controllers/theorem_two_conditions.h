#pragma once

/// @file
/// Theorem 2's conditions for the laws (12) and mirror on a model of any n (docs/theory/n-dof.md).
/// With A = [[0, I], [−K_p, −K_d]] the error dynamics of every mode between events and
/// Ĝ = I₂ ⊗ Π_ε the linearised impact map on the error:
///
///  - P = Pᵀ ≻ 0;
///  - flow, modes a and b: AᵀP + PA ≺ 0 (the LMI (13) with matrix gains);
///  - flow, mode c: AᵀQ + QA ≺ 0 with Q = Ĝ⁻ᵀ P Ĝ⁻¹ (V_c = |Ĝ⁻¹ e_c|²_P);
///  - jumps (10b)/(10c): at a first impact the tracked error is continuous (V_b⁺ = V_a⁻,
///    V_c⁺ = V_a⁻) when the jump is G_ε, and at a second impact V_a⁺ = |Ĝ e|²_P ≤ |e|²_P when
///    ĜᵀPĜ ⪯ P: λ_max(P⁻¹ĜᵀPĜ) ≤ 1;
///  - and, because the plant's impact map is G_ε only at q* for a model whose M or W vary, the
///    jump conditions checked numerically at seeded random states on the constraint near q*
///    with the model's own impact law (both copies, first and second impacts).
/// For scalar gains and P = P₂ ⊗ M* the first four hold whenever the 1-DOF (13) holds for P₂
/// (proved in docs/theory/n-dof.md); for a `linear` model the last is rounding. For n = 1 the flow
/// condition is the LMI (13) and the others hold for every ε ≤ 1 (mode c's Q is P/ε², Ĝ = −ε I).

#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/models/mechanical_model.h"

namespace hytrack {

struct TheoremTwoReport {
  double p_min_eigenvalue = 0.0;       ///< λ_min(P), > 0
  double flow_max_eigenvalue = 0.0;    ///< λ_max(AᵀP + PA), < 0
  double flow_c_max_eigenvalue = 0.0;  ///< λ_max(AᵀQ + QA), < 0
  double jump_max_ratio = 0.0;         ///< λ_max(P⁻¹ĜᵀPĜ), ≤ 1
  /// The largest relative rise (V⁺ − V⁻)/V⁻ over the sampled jumps with the model's impact law
  /// (≤ 1e-9 for the conditions to hold), and how many were sampled.
  double sampled_jump_rise = 0.0;
  int samples = 0;
  /// The law's ε is the model's (else V is not continuous at first impacts: the mirror law on
  /// a plant with ε < 1, as for 1 DOF).
  bool restitution_matches = true;
  /// The linearised map is the impact map wherever it applies (an affine model: constant M and
  /// W); otherwise only at q*, and the sampled rise is an observation, not a condition.
  bool linearization_exact = true;

  /// Every condition: P ≻ 0, both flow LMIs, the jump bound, the law's ε, and for an exact
  /// linearisation the sampled jumps. Theorem 2 then applies (linear model) or its conditions
  /// hold at q* (other models: V is monitored along runs instead).
  bool Holds() const;
  /// The conditions on P and the gains alone, the law's ε aside (the mirror law on a plant with
  /// ε < 1 fails only that one): what a run's gate asks.
  bool GainsHold() const;
  /// The first condition on P and the gains that fails, in words (e.g. "the LMI (13)
  /// A'P + PA < 0 is violated (max eigenvalue 0.02 >= 0)"); empty when GainsHold().
  std::string FailedCondition() const;
  /// Guaranteed decay rate c of (10d) in modes a and b: V̇ ≤ −c V with
  /// c = λ_min(P^{-1/2} Q P^{-1/2}), Q = −(AᵀP + PA); 0 when the flow LMI fails.
  double decay_rate = 0.0;
  /// One line per condition: its value, the rule, and whether it holds.
  std::string Describe() const;
};

/// The conditions for `law` on `model`, the sampled ones at `samples` seeded random states.
TheoremTwoReport CheckTheoremTwo(const DissipativeTrackingLaw& law, const MechanicalModel& model, int samples = 200,
                                 unsigned seed = 1);

/// A P for the gains: P₂ ⊗ M* (P₂ from the 1-DOF Lyapunov equation AᵀP₂ + P₂A = −Q₂) when K_p
/// and K_d are multiples of I, which satisfies every condition above when (13) does; otherwise
/// the solution of AᵀP + PA = −(Q₂ ⊗ M*) (the flow LMI holds; the jump conditions are then for
/// CheckTheoremTwo to decide). For n = 1 and M* = 1 it is SynthesizeLyapunovMatrix(k_p, k_d, Q₂).
/// @throws std::invalid_argument when A is not Hurwitz or Q₂ is not positive definite.
Eigen::MatrixXd SynthesizeLyapunovMatrix(const Eigen::MatrixXd& kp, const Eigen::MatrixXd& kd,
                                         const Eigen::MatrixXd& m_star, const Eigen::Matrix2d& q2);

}  // namespace hytrack
