#include "hytrack/models/expression_mechanical_model.h"

#include <cmath>
#include <stdexcept>

#include <muParser.h>

#include "hytrack/models/expression_error.h"
#include "hytrack/models/validation.h"

namespace hytrack {

ExpressionMechanicalModel::ExpressionMechanicalModel(ExpressionModelDefinition definition) : d_(std::move(definition)) {
  const int n = d_.n;
  auto refuse = [](const std::string& field, const std::string& value, const std::string& rule) {
    throw std::invalid_argument("model." + field + " = " + value + ". Violated constraint: " + rule + ".");
  };
  if (n < 1 || n > 64) refuse("n", std::to_string(n), "1 <= n <= 64");
  if (static_cast<int>(d_.mass.size()) != n * n) refuse("M", std::to_string(d_.mass.size()) + " entries", "n x n = " + std::to_string(n * n) + " entries");
  if (static_cast<int>(d_.bias.size()) != n) refuse("h", std::to_string(d_.bias.size()) + " entries", "n = " + std::to_string(n) + " entries");
  if (!d_.gap_jacobian.empty() && static_cast<int>(d_.gap_jacobian.size()) != n) {
    refuse("W", std::to_string(d_.gap_jacobian.size()) + " entries", "n = " + std::to_string(n) + " entries (or none)");
  }
  std::string error;
  if (!CheckInHalfOpen("ExpressionModelDefinition", "restitution", d_.restitution, 0.0, 1.0, &error)) {
    throw std::invalid_argument(error);
  }
  q_.assign(static_cast<std::size_t>(n), 0.0);
  v_.assign(static_cast<std::size_t>(n), 0.0);
  std::string names = "t";
  for (int i = 1; i <= n; ++i) names += ", q" + std::to_string(i) + ", v" + std::to_string(i);
  auto make = [&](const std::string& text, const std::string& where, bool state_and_time) {
    auto p = std::make_unique<mu::Parser>();
    try {
      for (const auto& [name, value] : d_.constants) p->DefineConst(name, value);
      for (int i = 0; i < n; ++i) {
        p->DefineVar("q" + std::to_string(i + 1), &q_[static_cast<std::size_t>(i)]);
        if (state_and_time) p->DefineVar("v" + std::to_string(i + 1), &v_[static_cast<std::size_t>(i)]);
      }
      if (state_and_time) p->DefineVar("t", &t_);
      p->SetExpr(text);
      p->Eval();
    } catch (const mu::Parser::exception_type& e) {
      refuse(where, "'" + text + "'", "a valid expression (" +
                                          DescribeExpressionError(e.GetMsg(), e.GetToken(), e.GetPos(),
                                                                  state_and_time ? names : "q1 ... qn") + ")");
    }
    return p;
  };
  for (int i = 0; i < n * n; ++i) {
    mass_.push_back(make(d_.mass[static_cast<std::size_t>(i)], "M[" + std::to_string(i / n) + "][" + std::to_string(i % n) + "]", false));
  }
  for (int i = 0; i < n; ++i) bias_.push_back(make(d_.bias[static_cast<std::size_t>(i)], "h[" + std::to_string(i) + "]", true));
  gap_ = make(d_.gap, "g_N", false);
  for (int i = 0; i < static_cast<int>(d_.gap_jacobian.size()); ++i) {
    jacobian_.push_back(make(d_.gap_jacobian[static_cast<std::size_t>(i)], "W[" + std::to_string(i) + "]", false));
  }
  // A given W must be the derivative of g_N.
  int component = 0;
  std::string why;
  if (!jacobian_.empty() && !GapJacobianIsTheDerivative(*this, &component, &why)) {
    refuse("W[" + std::to_string(component) + "]", "'" + d_.gap_jacobian[static_cast<std::size_t>(component)] + "'", why);
  }
}

ExpressionMechanicalModel::~ExpressionMechanicalModel() = default;

void ExpressionMechanicalModel::Bind(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  t_ = t;
  for (int i = 0; i < d_.n; ++i) {
    q_[static_cast<std::size_t>(i)] = q(i);
    v_[static_cast<std::size_t>(i)] = v.size() == d_.n ? v(i) : 0.0;
  }
}

double ExpressionMechanicalModel::Eval(mu::Parser& p, const char* what, int index) const {
  try {
    return p.Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw std::runtime_error(std::string("model.") + what + "[" + std::to_string(index) + "] failed: " + e.GetMsg());
  }
}

void ExpressionMechanicalModel::CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  Bind(0.0, q, Eigen::VectorXd());
  M->resize(d_.n, d_.n);
  for (int i = 0; i < d_.n * d_.n; ++i) (*M)(i / d_.n, i % d_.n) = Eval(*mass_[static_cast<std::size_t>(i)], "M", i);
}

void ExpressionMechanicalModel::CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  Bind(t, q, v);
  h->resize(d_.n);
  for (int i = 0; i < d_.n; ++i) (*h)(i) = Eval(*bias_[static_cast<std::size_t>(i)], "h", i);
}

double ExpressionMechanicalModel::CalcGap(const ConstVectorRef& q) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  Bind(0.0, q, Eigen::VectorXd());
  return Eval(*gap_, "g_N", 0);
}

void ExpressionMechanicalModel::CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const {
  if (jacobian_.empty()) {
    *W = NumericGapJacobian(*this, q);
    return;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  Bind(0.0, q, Eigen::VectorXd());
  W->resize(d_.n);
  for (int i = 0; i < d_.n; ++i) (*W)(i) = Eval(*jacobian_[static_cast<std::size_t>(i)], "W", i);
}

double ExpressionMechanicalModel::CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const {
  return NumericGapBias(*this, q, v);
}

std::string ExpressionMechanicalModel::Describe() const {
  return "expression(n = " + std::to_string(d_.n) + ", g_N = " + d_.gap + ", restitution = " + FormatShortest(d_.restitution) + ")";
}

}  // namespace hytrack
