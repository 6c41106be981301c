#pragma once

/// @file
/// The paper's plant (1)–(3): one degree of freedom with unit mass, the constraint at x1 = 0,
/// a force f(t, x) and Newton's restitution ε, as a MechanicalModel.

#include <memory>
#include <string>

#include "hytrack/models/force.h"
#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// The 1-DOF mechanical system (1)–(3) with unit mass and the constraint at x1 = 0:
///   flow  ẋ = (x2, f(t, x) + u + λ),  x ∈ C = [0, ∞) × ℝ,                    (1a), (3a)
///   jump  x⁺ = g(x) = (x1, −ε x2),    x ∈ D = {0} × (−∞, 0),                   (1b), (3b)
/// with the contact force λ of (2) acting only at x = (0, 0). As a model: q = x1, v = x2,
/// M = 1, h(t, q, v) = −f(t, q, v), B = 1, g_N = q, W = 1, Ẇv = 0, so that Newton's law
/// v⁺ = v⁻ − (1 + ε) M⁻¹Wᵀ(W M⁻¹Wᵀ)⁻¹ W v⁻ is (1b) and the contact force is (2). The force's
/// pieces are the model's (Piece, NextBreakpoint, CalcBiasTermOnPiece); CalcBiasTerm(t, …)
/// evaluates f on the piece that holds just after t.
class OneDofPlant final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when `force` is null or ε ∉ (0, 1] (the message names it).
  OneDofPlant(std::shared_ptr<const Force> force, double restitution);

  const Force& force() const { return *force_; }
  const std::shared_ptr<const Force>& force_ptr() const { return force_; }
  /// g of (1b): (x1, −ε x2).
  State Jump(const State& x) const { return State(x(0), -restitution_ * x(1)); }

  int num_dofs() const override { return 1; }
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  void CalcBiasTermOnPiece(double t, const ConstVectorRef& q, const ConstVectorRef& v, int piece,
                           Eigen::VectorXd* h) const override;
  int Piece(double t_begin, double t_end) const override { return force_->Piece(t_begin, t_end); }
  double NextBreakpoint(double t) const override { return force_->NextBreakpoint(t); }
  double CalcGap(const ConstVectorRef& q) const override { return q(0); }
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& /*q*/, const ConstVectorRef& /*v*/) const override { return 0.0; }
  double restitution() const override { return restitution_; }
  bool IsAffine() const override { return force_->IsAffine(); }
  bool HasConstantMassMatrix() const override { return true; }
  bool HasIdentityInputMatrix() const override { return true; }
  bool HasLinearConstraint() const override { return true; }
  std::string CoordinateUnit(int /*i*/) const override { return "m"; }
  std::string Describe() const override;

 private:
  std::shared_ptr<const Force> force_;
  double restitution_;
};

}  // namespace hytrack
