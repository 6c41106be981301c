#pragma once

/// @file
/// Theorem 2's conditions: the LMI (13) for given P, k_p, k_d, and synthesis of P from the
/// Lyapunov equation AᵀP + PA = −Q.

#include <string>

#include <Eigen/Core>

namespace hytrack {

/// A = [[0, 1], [−k_p, −k_d]], the error dynamics ė = A e of every mode of (12) between impacts.
Eigen::Matrix2d ErrorDynamicsMatrix(double kp, double kd);

/// The outcome of CheckTheoremTwo(): each condition of Theorem 2 on (P, k_p, k_d).
struct LmiReport {
  bool p_symmetric = false;
  bool p_positive_definite = false;
  double p_min_eigenvalue = 0.0;
  double p_max_eigenvalue = 0.0;
  /// Largest eigenvalue of PA + AᵀP; (13) holds when it is < 0.
  double lmi_max_eigenvalue = 0.0;
  /// Guaranteed decay rate c of (10d): V̇ ≤ −c V with c = λ_min(P^{-1/2} Q P^{-1/2}),
  /// Q = −(PA + AᵀP). Zero when (13) fails.
  double decay_rate = 0.0;
  /// True when P = Pᵀ ≻ 0 and (13) holds.
  bool Holds() const { return p_symmetric && p_positive_definite && lmi_max_eigenvalue < 0.0; }
  /// The first condition that fails, in words (e.g. "the LMI (13) PA + AᵀP ≺ 0 is violated
  /// (max eigenvalue 0.02 >= 0)"); empty when Holds().
  std::string FailedCondition() const;
  /// Several lines naming each condition and whether it holds.
  std::string Describe() const;
};

/// Checks P = Pᵀ ≻ 0 and the LMI (13) for the gains k_p, k_d.
LmiReport CheckTheoremTwo(const Eigen::Matrix2d& P, double kp, double kd);

/// Solves AᵀP + PA = −Q for P (unique when A is Hurwitz, i.e. k_p, k_d > 0).
/// @throws std::invalid_argument when k_p ≤ 0, k_d ≤ 0 or Q is not symmetric positive definite.
Eigen::Matrix2d SynthesizeLyapunovMatrix(double kp, double kd, const Eigen::Matrix2d& Q);

}  // namespace hytrack
