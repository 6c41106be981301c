#pragma once

/// @file
/// The contact forces of persistent contact on several frictionless unilateral constraints, as
/// an LCP at the acceleration level (literature.md). With one constraint in contact it is
/// ContactForce() of impact_law.h.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/models/lcp.h"

namespace hytrack {

/// The contact forces and accelerations of a contact phase.
struct MultiContactForceOutcome {
  bool solved = false;  ///< the LCP was solved (else `message` says why)
  std::string message;
  std::vector<int> in_contact;  ///< the constraints of the active set A, in increasing order
  Eigen::VectorXd lambda;       ///< λ (m entries, 0 outside A), ≥ 0
  Eigen::VectorXd acceleration;         ///< v̇ = M⁻¹ (f + W_Aᵀ λ_A) (n)
  Eigen::VectorXd normal_acceleration;  ///< γ̇ = W v̇ + Ẇ v (m)
  /// The constraints of A whose force is zero and whose normal acceleration is positive beyond
  /// the stabilisation: they lift off.
  std::vector<int> lifting;
  /// The rank of W_A M⁻¹ W_Aᵀ: below |A| for redundant contacts (λ not unique, v̇ unique).
  int rank = 0;
};

/// The forces of the contacts `in_contact` (indices into the m constraints) under the applied
/// force f = B u − h (n): λ_A solves
///   0 ≤ λ_A ⟂ γ̇_A − γ̇*_A ≥ 0,  γ̇_A = W_A M⁻¹ (f + W_Aᵀ λ_A) + (Ẇ v)_A,
/// with γ̇*_i = −2α γ_i − α² g_i the target of the stabilisation (α = `stabilization` [1/s]; 0
/// keeps γ̇_A ≥ 0 exactly), so the LCP of w = D λ_A + b, D = W_A M⁻¹ W_Aᵀ,
/// b = W_A M⁻¹ f + (Ẇ v)_A − γ̇*_A (SolveLcp). A contact whose λ_i is 0 and whose w_i is
/// positive (beyond the LCP's tolerance) is in `lifting`: the motion goes on with the others.
/// The LCP is solvable when it is feasible (D is positive semidefinite); it is infeasible only
/// for dependent contacts (y ≥ 0 with W_Aᵀ y = 0) whose biases disagree (yᵀ b < 0), which
/// consistent kinematics do not produce. That case is reported (`solved` false), not guessed.
/// `gaps` is g, `normal_velocity` γ = W v and `bias` Ẇ v (m entries each).
/// @throws std::invalid_argument when the sizes disagree, M is not symmetric positive definite,
/// an index is out of range or repeated, or α < 0.
MultiContactForceOutcome SolveMultiContactForces(const Eigen::MatrixXd& M, const Eigen::MatrixXd& W,
                                                 const Eigen::VectorXd& gaps, const Eigen::VectorXd& normal_velocity,
                                                 const Eigen::VectorXd& bias, const Eigen::VectorXd& force,
                                                 const std::vector<int>& in_contact, double stabilization = 0.0,
                                                 const LcpOptions& options = {});

}  // namespace hytrack
