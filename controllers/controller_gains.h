#pragma once

/// @file
/// The parameters the tracking laws share: the gain matrices K_p, K_d of the computed-torque
/// error dynamics ë + K_d ė + K_p e = 0, the matrix P of the Lyapunov functions (11), and the
/// restitution coefficient the law assumes. For n = 1 they are the paper's k_p, k_d of (12)
/// and its 2 × 2 P.

#include <string>

#include <Eigen/Core>

namespace hytrack {

struct ControllerGains {
  /// K_p (n × n) [1/s²]; the paper's k_p = 0.2 by default (n = 1).
  Eigen::MatrixXd kp = Eigen::MatrixXd::Constant(1, 1, 0.2);
  /// K_d (n × n) [1/s]; the paper's k_d = 0.4 by default (n = 1).
  Eigen::MatrixXd kd = Eigen::MatrixXd::Constant(1, 1, 0.4);
  /// P = Pᵀ ≻ 0 of (11) (2n × 2n, ordered as the error (e_q, e_v)); the default is the paper's
  /// P for k_p = 0.2, k_d = 0.4.
  Eigen::MatrixXd P = PaperP();
  /// The law's ε ∈ (0, 1].
  double restitution = 0.5;

  /// n, the size of K_p.
  int dofs() const { return static_cast<int>(kp.rows()); }
  /// [[1.25, 1.25], [1.25, 3.75]], Section V's P.
  static Eigen::MatrixXd PaperP();
  /// n = 1: k_p, k_d scalars and a 2 × 2 P.
  static ControllerGains OneDof(double kp, double kd, const Eigen::Matrix2d& P, double restitution);
  /// k_p I, k_d I for n DOF and the given P (2n × 2n).
  static ControllerGains Diagonal(int n, double kp, double kd, const Eigen::MatrixXd& P, double restitution);

  /// K_p and K_d finite, n × n with the same n ≥ 1, and the error dynamics
  /// A = [[0, I], [−K_p, −K_d]] Hurwitz (for n = 1: k_p, k_d > 0); P finite, 2n × 2n, symmetric
  /// (to 1e-12 relative) and positive definite; ε ∈ (0, 1]. The message names the field, its
  /// value and the rule.
  bool IsValid(std::string* error) const;
};

/// A matrix as "[[a, b], [c, d]]" with FormatShortest entries (a 1 × 1 matrix as its number).
std::string FormatMatrix(const Eigen::MatrixXd& m);

}  // namespace hytrack
