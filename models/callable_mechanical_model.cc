#include "hytrack/models/callable_mechanical_model.h"

#include <stdexcept>
#include <utility>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

constexpr const char* kOwner = "CallableModelDefinition";

void Refuse(const std::string& field, const std::string& value, const std::string& rule) {
  std::string error;
  Violation(kOwner, field.c_str(), value, rule, &error);
  throw std::invalid_argument(error);
}

}  // namespace

CallableMechanicalModel::CallableMechanicalModel(CallableModelDefinition definition) : d_(std::move(definition)) {
  if (d_.n < 1) Refuse("n", std::to_string(d_.n), "n >= 1");
  if (!d_.mass) Refuse("mass", "none", "a callable M(q)");
  if (!d_.bias) Refuse("bias", "none", "a callable h(t, q, v)");
  if (!d_.gap) Refuse("gap", "none", "a callable g_N(q)");
  if (!(d_.restitution > 0.0 && d_.restitution <= 1.0)) {
    Refuse("restitution", FormatShortest(d_.restitution), "0 < restitution <= 1");
  }
  int component = 0;
  std::string why;
  if (d_.gap_jacobian && !GapJacobianIsTheDerivative(*this, &component, &why)) {
    Refuse("gap_jacobian", "W[" + std::to_string(component) + "]", why);
  }
}

void CallableMechanicalModel::CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const {
  *M = d_.mass(q);
  if (M->rows() != d_.n || M->cols() != d_.n) {
    throw std::runtime_error(d_.name + ": M(q) is " + std::to_string(M->rows()) + " x " + std::to_string(M->cols()) +
                             ", not n x n = " + std::to_string(d_.n) + " x " + std::to_string(d_.n));
  }
}

void CallableMechanicalModel::CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v,
                                           Eigen::VectorXd* h) const {
  *h = d_.bias(t, q, v);
  if (h->size() != d_.n) {
    throw std::runtime_error(d_.name + ": h(t, q, v) has " + std::to_string(h->size()) + " entries, not n = " +
                             std::to_string(d_.n));
  }
}

double CallableMechanicalModel::CalcGap(const ConstVectorRef& q) const { return d_.gap(q); }

void CallableMechanicalModel::CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const {
  if (!d_.gap_jacobian) {
    *W = NumericGapJacobian(*this, q);
    return;
  }
  const Eigen::VectorXd w = d_.gap_jacobian(q);
  if (w.size() != d_.n) {
    throw std::runtime_error(d_.name + ": W(q) has " + std::to_string(w.size()) + " entries, not n = " +
                             std::to_string(d_.n));
  }
  *W = w.transpose();
}

std::string CallableMechanicalModel::Describe() const {
  return d_.name + "(n = " + std::to_string(d_.n) + ", restitution = " + FormatShortest(d_.restitution) + ")";
}

}  // namespace hytrack
