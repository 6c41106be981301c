#pragma once

#include <limits>
#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// The parameters of PlanarArm; lc and I left NaN are those of uniform links: lc = l/2,
/// I = m l²/12.
struct PlanarArmParameters {
  static constexpr double kUniform = std::numeric_limits<double>::quiet_NaN();
  double l1 = 0.5, l2 = 0.5;  ///< link lengths [m], > 0
  double m1 = 1.0, m2 = 1.0;  ///< link masses [kg], > 0
  double lc1 = kUniform, lc2 = kUniform;  ///< joint to centre of mass [m], in [0, l]; NaN: l/2
  double I1 = kUniform, I2 = kUniform;    ///< inertia about the centre of mass [kg m²], ≥ 0; NaN: m l²/12
  double gravity = 9.81;          ///< g [m/s²], ≥ 0, acting in −y
  double restitution = 0.7;       ///< ε ∈ (0, 1] (Siconos' TwoLinkManipulator uses 0.7)

  /// The parameters with the defaults of lc and I filled in.
  PlanarArmParameters Resolved() const;
  /// Finite; lengths and masses > 0; 0 ≤ lc ≤ l; I ≥ 0; g ≥ 0; ε ∈ (0, 1].
  bool IsValid(std::string* error) const;
};

/// A two-link arm in a vertical plane with its base on the floor (literature.md; Spong's
/// notation): q = (θ1, θ2), θ1 measured from the horizontal, θ2 relative to link 1, a motor at
/// each joint (B = I). The unilateral constraint is the end effector's height
/// g_N(q) = l1 sin θ1 + l2 sin(θ1 + θ2) ≥ 0 above the floor.
///   M11 = m1 lc1² + I1 + m2 (l1² + lc2² + 2 l1 lc2 cos θ2) + I2,
///   M12 = m2 (lc2² + l1 lc2 cos θ2) + I2,   M22 = m2 lc2² + I2,
///   h = C(q, v) v + G(q), k = m2 l1 lc2:
///   C v = (−k sin θ2 (2 θ̇1 θ̇2 + θ̇2²), k sin θ2 θ̇1²),
///   G = ((m1 lc1 + m2 l1) g cos θ1 + m2 lc2 g cos(θ1 + θ2), m2 lc2 g cos(θ1 + θ2)).
/// Tested against the Euler–Lagrange equations of T − U written from the links' kinematics and
/// differentiated numerically (test MechanicalModels.PlanarArmFollowsItsLagrangian).
class PlanarArm final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when `parameters` is not valid.
  explicit PlanarArm(const PlanarArmParameters& parameters = {});

  int num_dofs() const override { return 2; }
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  double CalcGap(const ConstVectorRef& q) const override;
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override;
  double restitution() const override { return p_.restitution; }
  std::string CoordinateUnit(int /*i*/) const override { return "rad"; }
  std::string Describe() const override;

  /// The end effector's position (x, y) [m].
  Eigen::Vector2d EndEffector(const Eigen::VectorXd& q) const;
  const PlanarArmParameters& parameters() const { return p_; }

 private:
  PlanarArmParameters p_;  // resolved
};

}  // namespace hytrack
