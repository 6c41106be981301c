#include "hytrack/controllers/impact_linearization.h"

#include <stdexcept>

#include <Eigen/Cholesky>

#include "hytrack/models/validation.h"

namespace hytrack {

ImpactLinearization ImpactLinearization::At(const MechanicalModel& model, const Eigen::VectorXd& q_star) {
  ImpactLinearization g;
  g.q_star = q_star;
  model.CalcMassMatrix(q_star, &g.m_star);
  model.CalcGapJacobian(q_star, &g.w_star);
  const Eigen::LLT<Eigen::MatrixXd> llt(g.m_star);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("ImpactLinearization: M(q*) is not positive definite at q* = " + FormatVector(q_star));
  }
  if (g.w_star.norm() <= 1e-12) {
    throw std::invalid_argument("ImpactLinearization: W(q*) = 0 at q* = " + FormatVector(q_star));
  }
  const Eigen::VectorXd m_inv_wt = llt.solve(g.w_star.transpose());
  g.normal = m_inv_wt * g.w_star / g.w_star.dot(m_inv_wt);
  return g;
}

Eigen::MatrixXd ImpactLinearization::Pi(double s) const {
  return Eigen::MatrixXd::Identity(normal.rows(), normal.cols()) - (1.0 + s) * normal;
}

Eigen::VectorXd ImpactLinearization::Map(double s, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  const Eigen::MatrixXd pi = Pi(s);
  Eigen::VectorXd out(2 * q.size());
  out << q_star + pi * (q - q_star), pi * v;
  return out;
}

}  // namespace hytrack
