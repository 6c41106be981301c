#include "hytrack/models/linear_mechanical_model.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

bool LinearMechanicalParameters::IsValid(std::string* error) const {
  const char* kStruct = "LinearMechanicalParameters";
  const Eigen::Index n = M.rows();
  // C and K: n × n, or empty for none.
  auto size = [&](const char* field, Eigen::Index rows, Eigen::Index cols) {
    if ((rows == 0 && cols == 0) || (rows == n && cols == n)) return true;
    return Violation(kStruct, field, std::to_string(rows) + " x " + std::to_string(cols),
                     std::string(field) + " is " + std::to_string(n) + " x " + std::to_string(n) +
                         " (n = " + std::to_string(n) + ", the size of M) or empty",
                     error);
  };
  if (n == 0 || M.cols() != n) {
    return Violation(kStruct, "M", std::to_string(M.rows()) + " x " + std::to_string(M.cols()), "M is square, n >= 1", error);
  }
  if (!CheckMassMatrix(M, std::string(kStruct) + "::M", error)) return false;
  if (!size("C", C.rows(), C.cols()) || !size("K", K.rows(), K.cols())) return false;
  if (force.size() != 0 && force.size() != n) {
    return Violation(kStruct, "force", "a vector of length " + std::to_string(force.size()),
                     "length n = " + std::to_string(n), error);
  }
  if (w.size() != n) {
    return Violation(kStruct, "w", "a vector of length " + std::to_string(w.size()), "length n = " + std::to_string(n), error);
  }
  if (!C.allFinite() || !K.allFinite() || !force.allFinite() || !w.allFinite() || !std::isfinite(c)) {
    return Violation(kStruct, "C, K, force, w, c", "non-finite", "finite", error);
  }
  if (w.isZero(0.0)) return Violation(kStruct, "w", "0", "w != 0 (the constraint's normal)", error);
  return CheckInHalfOpen(kStruct, "restitution", restitution, 0.0, 1.0, error);
}

LinearMechanicalModel::LinearMechanicalModel(LinearMechanicalParameters parameters) : p_(std::move(parameters)) {
  std::string error;
  if (!p_.IsValid(&error)) throw std::invalid_argument(error);
  const Eigen::Index n = p_.M.rows();
  if (p_.C.size() == 0) p_.C = Eigen::MatrixXd::Zero(n, n);
  if (p_.K.size() == 0) p_.K = Eigen::MatrixXd::Zero(n, n);
  if (p_.force.size() == 0) p_.force = Eigen::VectorXd::Zero(n);
}

void LinearMechanicalModel::CalcMassMatrix(const ConstVectorRef& /*q*/, Eigen::MatrixXd* M) const { *M = p_.M; }

void LinearMechanicalModel::CalcBiasTerm(double /*t*/, const ConstVectorRef& q, const ConstVectorRef& v,
                                         Eigen::VectorXd* h) const {
  *h = p_.C * v + p_.K * q - p_.force;
}

double LinearMechanicalModel::CalcGap(const ConstVectorRef& q) const { return p_.w.dot(q) - p_.c; }

void LinearMechanicalModel::CalcGapJacobian(const ConstVectorRef& /*q*/, Eigen::RowVectorXd* W) const {
  *W = p_.w.transpose();
}

double LinearMechanicalModel::CalcGapBias(const ConstVectorRef& /*q*/, const ConstVectorRef& /*v*/) const {
  return 0.0;
}

std::string LinearMechanicalModel::Describe() const {
  return "linear(n = " + std::to_string(num_dofs()) + ", restitution = " + FormatShortest(p_.restitution) + ")";
}

}  // namespace hytrack
