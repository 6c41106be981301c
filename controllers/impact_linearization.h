#pragma once

/// @file
/// The linear extension of the impact map that the n-DOF laws (12) and the mirror law track
/// through (docs/theory/n-dof.md). About a configuration q* on the constraint, with
/// M* = M(q*), W* = W(q*) and the M*-orthogonal normal projector N = M*⁻¹W*ᵀ W* / (W* M*⁻¹W*ᵀ),
///
///   G_ε(q, v) = (q* + Π_ε (q − q*),  Π_ε v),   Π_ε = I − (1 + ε) N,
///
/// which keeps the tangent plane of the constraint at q* and the motion M*-orthogonal to the
/// normal, and maps the normal gap W*(q − q*) and the normal velocity W* v to −ε times
/// themselves. Π_ε v is the impact law's v⁺ at q* exactly; for a `linear` model (constant M,
/// g_N = wᵀq − c) G_ε is the impact map itself wherever it applies, for any q* on the
/// constraint. Its inverse is G with Π_ε⁻¹ = I − (1 + 1/ε) N. For n = 1 (M = 1, W = 1, q* = 0)
/// G_ε(x) = −ε x, the map behind the errors x + r/ε and x + εr of (12).

#include <memory>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

struct ImpactLinearization {
  Eigen::VectorXd q_star;    ///< the configuration on the constraint it is taken at
  Eigen::MatrixXd normal;    ///< N = M*⁻¹W*ᵀ W* / (W* M*⁻¹W*ᵀ), a projector (N² = N)
  Eigen::RowVectorXd w_star; ///< W(q*)
  Eigen::MatrixXd m_star;    ///< M(q*)

  /// At q* of `model`. @throws std::invalid_argument when M(q*) is not positive definite or
  /// W(q*) vanishes (naming q*).
  static ImpactLinearization At(const MechanicalModel& model, const Eigen::VectorXd& q_star);

  /// Π_s = I − (1 + s) N: s = ε is the impact's velocity map, s = 1/ε its inverse.
  Eigen::MatrixXd Pi(double s) const;
  /// The state map (q, v) ↦ (q* + Π_s (q − q*), Π_s v) (of a stacked 2n-vector).
  Eigen::VectorXd Map(double s, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
};

}  // namespace hytrack
