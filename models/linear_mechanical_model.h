#pragma once

#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// The parameters of LinearMechanicalModel; IsValid() is the one validation path.
struct LinearMechanicalParameters {
  Eigen::MatrixXd M;      ///< mass matrix, symmetric positive definite (n × n) [kg]
  Eigen::MatrixXd C;      ///< damping (n × n) [N s/m]; empty means 0
  Eigen::MatrixXd K;      ///< stiffness (n × n) [N/m]; empty means 0
  Eigen::VectorXd force;  ///< constant generalised force f (n) [N], e.g. gravity; empty means 0
  Eigen::VectorXd w;      ///< constraint normal: g_N(q) = wᵀ q − c ≥ 0, w ≠ 0 (n)
  double c = 0.0;         ///< constraint offset [m]
  double restitution = 0.5;  ///< ε ∈ (0, 1]

  /// Sizes agree (M n × n, C, K n × n or empty, force and w of length n), M is SPD, C and K are
  /// finite, w ≠ 0, ε ∈ (0, 1]. The message names the field, its value and the rule.
  bool IsValid(std::string* error) const;
};

/// M v̇ + C v + K q − f = u + w λ, g_N = wᵀ q − c: a linear n-DOF system against one plane,
/// affine between events. A two-mass oscillator whose first mass hits a stop at q1 = 0 is
/// M = diag(m1, m2), K = [[k1 + k2, −k2], [−k2, k2]], w = (1, 0).
class LinearMechanicalModel final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when `parameters` is not valid.
  explicit LinearMechanicalModel(LinearMechanicalParameters parameters);

  int num_dofs() const override { return static_cast<int>(p_.M.rows()); }
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  double CalcGap(const ConstVectorRef& q) const override;
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override;
  double restitution() const override { return p_.restitution; }
  bool IsAffine() const override { return true; }
  std::string Describe() const override;

  const LinearMechanicalParameters& parameters() const { return p_; }

 private:
  LinearMechanicalParameters p_;
};

}  // namespace hytrack
