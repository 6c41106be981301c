#pragma once

/// @file
/// The generalised Newton impact law for several frictionless unilateral constraints g(q) ∈ Rᵐ,
/// g ≥ 0, W = ∂g/∂q (m × n), as an LCP in the impulses (literature.md; Glocker, Siconos'
/// event-driven impact problem). With one closed constraint it is ApplyImpactLaw().

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/models/lcp.h"

namespace hytrack {

/// Which constraints take part in an impact and how.
struct MultiContactImpactOptions {
  /// A constraint is closed when g_i ≤ gap_tolerance [m or rad, the gap's unit].
  double gap_tolerance = 1e-9;
  /// A closed constraint is at rest (γ_i⁻ = 0: it may push, with no restitution) when
  /// |γ_i⁻| ≤ velocity_tolerance [gap unit/s]; below −velocity_tolerance it is impacting.
  double velocity_tolerance = 1e-9;
  LcpOptions lcp;  ///< how the impulse LCP is solved

  /// False, with "MultiContactImpactOptions::<field> = <value>. Violated constraint: <rule>.",
  /// when a field (or lcp's) breaks its rule.
  bool IsValid(std::string* error) const;
};

/// What an impact of several constraints does.
struct MultiContactImpactOutcome {
  bool solved = false;  ///< the LCP was solved (else `message` says why and v_post = v⁻)
  std::string message;
  /// The constraints in the impact: closed (g_i ≤ gap_tolerance) and not separating
  /// (γ_i⁻ ≤ velocity_tolerance), in increasing order.
  std::vector<int> involved;
  Eigen::VectorXd impulse;                ///< Λ (m entries, 0 outside `involved`), ≥ 0
  Eigen::VectorXd v_post;                 ///< v⁺ = v⁻ + M⁻¹ Wᵀ Λ
  Eigen::VectorXd normal_velocity_pre;    ///< γ⁻ = W v⁻ (m)
  Eigen::VectorXd normal_velocity_post;   ///< γ⁺ = W v⁺ (m)
  double energy_loss = 0.0;               ///< T⁻ − T⁺ = −½ Λᵀ(γ⁺ + γ⁻) ≥ 0 [J]
  /// The rank of the Delassus matrix W_I M⁻¹ W_Iᵀ of the involved constraints: below their
  /// number when they are redundant. Λ is then not unique, v⁺ is (LcpSolution::rank).
  int rank = 0;
  double lcp_residual = 0.0;  ///< LcpSolution::residual
};

/// The impact at (q, v⁻) of the constraints with gaps g, Jacobian W and restitutions ε_i ∈ [0, 1]:
/// with I the involved constraints (MultiContactImpactOutcome::involved), D = W_I M⁻¹ W_Iᵀ and
/// ε_i set to 0 for those at rest, Λ_I solves
///   0 ≤ Λ_I ⟂ γ_I⁺ + ε_I γ_I⁻ ≥ 0,  γ_I⁺ = γ_I⁻ + D Λ_I,
/// that is the LCP of w = D Λ_I + (1 + ε_I) ∘ γ_I⁻ (SolveLcp). A constraint whose impulse is 0
/// leaves with γ_i⁺ ≥ −ε_i γ_i⁻: faster than Newton's law alone (it is pulled away by another
/// contact's impulse). This is the simultaneous impact, not a sequence of single impacts: a stack
/// of two balls dropped together on a floor bounces as one body. Nothing involved: v⁺ = v⁻.
/// @throws std::invalid_argument when the sizes disagree (M n × n, W m × n, v n, g and ε m), M is
/// not symmetric positive definite, an ε_i is outside [0, 1] or `options` is not valid.
MultiContactImpactOutcome ApplyMultiContactImpact(const Eigen::MatrixXd& M, const Eigen::MatrixXd& W,
                                                  const Eigen::VectorXd& gaps, const Eigen::VectorXd& v_pre,
                                                  const Eigen::VectorXd& restitution,
                                                  const MultiContactImpactOptions& options = {});

}  // namespace hytrack
