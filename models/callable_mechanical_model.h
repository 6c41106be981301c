#pragma once

/// @file
/// An n-DOF model from callables (Python callables, as forces already are):
/// M(q), h(t, q, v), g_N(q) and optionally W(q); W, when not given, and Ẇv by central
/// differences (NumericGapJacobian, NumericGapBias). The callables must be thread-safe (a Python
/// one takes the GIL).

#include <functional>
#include <string>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

struct CallableModelDefinition {
  int n = 1;  ///< degrees of freedom, ≥ 1
  std::function<Eigen::MatrixXd(const Eigen::VectorXd& q)> mass;  ///< M(q), n × n
  std::function<Eigen::VectorXd(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v)> bias;  ///< h, n
  std::function<double(const Eigen::VectorXd& q)> gap;  ///< g_N(q)
  /// W(q) = ∂g_N/∂q (n entries); empty: central differences of g_N. Given, it is checked
  /// against them (GapJacobianIsTheDerivative).
  std::function<Eigen::VectorXd(const Eigen::VectorXd& q)> gap_jacobian;
  double restitution = 0.5;  ///< ε ∈ (0, 1]
  std::string name = "callable";  ///< for Describe() and messages
};

class CallableMechanicalModel final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when n < 1, M, h or g_N is missing, ε ∉ (0, 1], or a given W
  ///         is not the derivative of g_N ("CallableModelDefinition::gap_jacobian = … Violated
  ///         constraint: the derivative of g_N …").
  explicit CallableMechanicalModel(CallableModelDefinition definition);

  int num_dofs() const override { return d_.n; }
  /// @throws std::runtime_error when the callable returns a matrix that is not n × n (naming it).
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  double CalcGap(const ConstVectorRef& q) const override;
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override {
    return NumericGapBias(*this, q, v);
  }
  double restitution() const override { return d_.restitution; }
  std::string Describe() const override;

 private:
  CallableModelDefinition d_;
};

}  // namespace hytrack
