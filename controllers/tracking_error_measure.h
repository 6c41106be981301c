#pragma once

/// @file
/// The tracking error measure d_ε of (5) for a model of any n with one unilateral constraint
/// (the derivation for n > 1 is in docs/theory/n-dof.md). The coordinates generalising M_ε of (4) are
///
///   Φ(q, v) = (P* q,  g_N(q),  P(q) v,  α(γ) γ),   γ = W(q) v,  α = 1/ε for γ > 0, else 1,
///
/// with P(q) = I − n(q) W(q), n(q) = M(q)⁻¹W(q)ᵀ / (W(q) M(q)⁻¹ W(q)ᵀ) (the M-orthogonal split of
/// v into its normal part n γ and the part P v that an impact keeps), and P* = P(q*) at a fixed
/// configuration q* on the constraint (the reference's impact configuration): P* q and g_N(q)
/// are the tangential and normal position coordinates. R flips the normal blocks (g_N and αγ),
///
///   d_ε(r, x) = min(|Φ(x) − Φ(r)|, |Φ(x) − R Φ(r)|),
///
/// with the Euclidean norm of the stacked 2n + 2 entries. An impact of either copy at q on the
/// constraint keeps q (so P* q, and g_N = 0 = −g_N) and P(q) v, and maps γ to −εγ, so αγ to −γ:
/// Φ(x⁺) = R Φ(x⁻). As R is an involutive isometry, d_ε is unchanged by a jump of either copy,
/// at any configuration on the constraint, for any model (proved in docs/theory/n-dof.md; tested at
/// random states of `linear` and `planar_arm`). For n = 1 (M = 1, W = 1, g_N = q) P = P* = 0 and
/// d_ε is (5); for n = 1 with a linear constraint the measure is computed in scalars. For a
/// `linear` model P(q) = P* everywhere.

#include <algorithm>
#include <memory>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

class TrackingErrorMeasure {
 public:
  /// `q_star` fixes P* (any configuration on the constraint; the reference's impact
  /// configuration by convention); ε ∈ (0, 1] is the restitution d_ε is built for.
  /// @throws std::invalid_argument when ε is outside (0, 1], q* has the wrong size, or M(q*)
  ///         is not positive definite or W(q*) = 0.
  TrackingErrorMeasure(std::shared_ptr<const MechanicalModel> model, const Eigen::VectorXd& q_star, double epsilon);

  /// Φ(q, v) (2n + 2 entries: P* q, g_N, P(q) v, αγ).
  Eigen::VectorXd Coordinates(const ConstVectorRef& q, const ConstVectorRef& v) const;
  /// R Φ: the normal entries (g_N and αγ, at n and 2n + 1) negated.
  Eigen::VectorXd Mirror(const Eigen::VectorXd& phi) const;
  /// d_ε(r, x).
  double Distance(const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& x_q,
                  const ConstVectorRef& x_v) const;
  /// d_ε(r, x)²: sqrt of it is Distance() to the bit (a caller that keeps the squares of many
  /// rows takes the roots only of those it reports).
  double SquaredDistance(const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& x_q,
                         const ConstVectorRef& x_v) const;
  double epsilon() const { return epsilon_; }
  const MechanicalModel& model() const { return *model_; }

  /// Whether the model has n = 1 and a linear constraint, where SquaredDistanceOfScalars()
  /// gives SquaredDistance() from the four coordinates without vector arguments.
  bool scalar() const { return scalar_; }
  /// SquaredDistance() for scalar(): (5) with M_ε of (4) on the gap g_N = w q − c and the
  /// normal velocity γ = w v.
  double SquaredDistanceOfScalars(double r_q, double r_v, double x_q, double x_v) const {
    const double gr = w_ * r_q - c_, gx = w_ * x_q - c_;
    double vr = w_ * r_v, vx = w_ * x_v;
    if (vr > 0.0) vr *= inverse_epsilon_;
    if (vx > 0.0) vx *= inverse_epsilon_;
    const double minus = (gx - gr) * (gx - gr) + (vx - vr) * (vx - vr);
    const double plus = (gx + gr) * (gx + gr) + (vx + vr) * (vx + vr);
    return std::min(minus, plus);
  }

  /// The numerical check of the invariance (hytrack check): at `samples` seeded random states
  /// near q* moved onto the constraint (Newton steps along Wᵀ) with a normal velocity into it,
  /// the largest relative change |d_ε(r, x⁺) − d_ε(r, x⁻)| / max(1, d_ε(r, x⁻)) under a jump of
  /// x (and of r, and of both), r another random state. Rounding-level (≤ 1e-12) for every model
  /// whose W is the derivative of g_N.
  double JumpInvarianceDefect(const Eigen::VectorXd& q_star, int samples, unsigned seed) const;

 private:
  // P(q) = I − n(q) W(q).
  Eigen::MatrixXd Projection(const ConstVectorRef& q, Eigen::RowVectorXd* W) const;

  std::shared_ptr<const MechanicalModel> model_;
  double epsilon_;
  double inverse_epsilon_;
  Eigen::MatrixXd p_star_;
  // n = 1 with a linear constraint: g_N = w q − c, γ = w v.
  bool scalar_ = false;
  double w_ = 1.0, c_ = 0.0;
};

}  // namespace hytrack
