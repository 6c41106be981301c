#pragma once

/// @file
/// The small linear complementarity problems of several unilateral constraints (literature.md):
/// find z with w = D z + b, 0 ≤ z ⟂ w ≥ 0, for D symmetric positive semidefinite and a few
/// unknowns, solved exactly by enumerating the index sets.

#include <string>

#include <Eigen/Core>

namespace hytrack {

/// How SolveLcp() decides.
struct LcpOptions {
  /// z_i ≥ −tolerance, w_i ≥ −tolerance and |z_i w_i| ≤ tolerance, relative to
  /// max(1, |D|∞, |b|∞).
  double tolerance = 1e-10;
  /// At most this many unknowns (2^max_size index sets are tried), ≤ 20.
  int max_size = 12;

  /// False, with "LcpOptions::<field> = <value>. Violated constraint: <rule>.", when a field
  /// breaks its rule.
  bool IsValid(std::string* error) const;
};

/// What SolveLcp() found.
struct LcpSolution {
  bool solved = false;    ///< z and w satisfy the LCP to LcpOptions::tolerance
  Eigen::VectorXd z, w;   ///< the solution and w = D z + b (empty when !solved)
  /// The unknowns with z_i > 0 (or, for a degenerate solution, the index set it came from):
  /// bit i set for unknown i.
  unsigned long active = 0;
  /// The rank of D, from the pivoted QR of the full matrix: below D.rows() when the constraints
  /// are redundant (D singular). Then z need not be unique, but D z and w are.
  int rank = 0;
  /// The largest violation of z ≥ 0, w ≥ 0 and z_i w_i = 0 (absolute).
  double residual = 0.0;
  /// Why !solved: D not square, symmetric or positive semidefinite, too many unknowns, or no
  /// index set gives a solution (impossible for positive semidefinite D and a feasible b).
  std::string message;
};

/// The LCP w = D z + b, 0 ≤ z ⟂ w ≥ 0, for D (m × m) symmetric positive semidefinite, by
/// enumeration: for each index set S (in order of size) z_S solves D_SS z_S = −b_S (the
/// minimum-norm solution of a complete orthogonal decomposition, so a singular D_SS of redundant
/// constraints is handled), z is 0 off S, and the first S whose z and w pass every condition is
/// returned. For positive semidefinite D, w and D z are the same at every solution (the difference
/// of two solutions has (z₁ − z₂)ᵀ D (z₁ − z₂) = 0), so which one is found does not change them.
/// @throws std::invalid_argument when `options` is not valid.
LcpSolution SolveLcp(const Eigen::MatrixXd& D, const Eigen::VectorXd& b, const LcpOptions& options = {});

}  // namespace hytrack
