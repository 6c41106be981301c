#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hytrack/models/mechanical_model.h"

namespace mu {
class Parser;
}

namespace hytrack {

/// An n-DOF model written as muparser expressions.
struct ExpressionModelDefinition {
  int n = 1;                          ///< degrees of freedom, ≥ 1
  std::vector<std::string> mass;      ///< M(q): n·n entries, row by row, in q1…qn
  std::vector<std::string> bias;      ///< h(t, q, v): n entries in t, q1…qn, v1…vn
  std::string gap;                    ///< g_N(q) in q1…qn
  /// W = ∂g_N/∂q: n entries in q1…qn, or empty to differentiate g_N numerically. Given, it is
  /// checked against the central difference of g_N at q = 0 and at 8 seeded random states.
  std::vector<std::string> gap_jacobian;
  std::map<std::string, double> constants;  ///< names usable in every expression
  double restitution = 0.5;                 ///< ε ∈ (0, 1]
};

/// M, h, g_N (and W) from text: W, when not given, and Ẇv are central differences (step 1e-6
/// relative; about 1e-9 accurate for smooth expressions). M is checked symmetric positive
/// definite where the simulator asks for it. Evaluations are serialised (muparser is not
/// thread-safe); build one model per concurrent run.
class ExpressionMechanicalModel final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument for a wrong count of entries, an expression that does not
  ///         parse or uses an unknown name (naming the entry), or a given W that is not the
  ///         derivative of g_N (naming the entry, the state and both values).
  explicit ExpressionMechanicalModel(ExpressionModelDefinition definition);
  ~ExpressionMechanicalModel() override;

  int num_dofs() const override { return d_.n; }
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  double CalcGap(const ConstVectorRef& q) const override;
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override;
  double restitution() const override { return d_.restitution; }
  std::string Describe() const override;

 private:
  void Bind(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  double Eval(mu::Parser& p, const char* what, int index) const;

  ExpressionModelDefinition d_;
  std::vector<std::unique_ptr<mu::Parser>> mass_, bias_, jacobian_;
  std::unique_ptr<mu::Parser> gap_;
  mutable std::mutex mutex_;
  mutable std::vector<double> q_, v_;  // bound to the parsers' q1…qn, v1…vn
  mutable double t_ = 0.0;
};

}  // namespace hytrack
