#include "hytrack/models/planar_arm.h"

#include <cmath>
#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

PlanarArmParameters PlanarArmParameters::Resolved() const {
  PlanarArmParameters p = *this;
  if (std::isnan(p.lc1)) p.lc1 = 0.5 * p.l1;
  if (std::isnan(p.lc2)) p.lc2 = 0.5 * p.l2;
  if (std::isnan(p.I1)) p.I1 = p.m1 * p.l1 * p.l1 / 12.0;
  if (std::isnan(p.I2)) p.I2 = p.m2 * p.l2 * p.l2 / 12.0;
  return p;
}

bool PlanarArmParameters::IsValid(std::string* error) const {
  const char* k = "PlanarArmParameters";
  const PlanarArmParameters p = Resolved();
  if (!CheckPositive(k, "l1", l1, error) || !CheckPositive(k, "l2", l2, error) ||
      !CheckPositive(k, "m1", m1, error) || !CheckPositive(k, "m2", m2, error) ||
      !CheckNonNegative(k, "lc1", p.lc1, error) || !CheckNonNegative(k, "lc2", p.lc2, error) ||
      !CheckNonNegative(k, "I1", p.I1, error) || !CheckNonNegative(k, "I2", p.I2, error) ||
      !CheckNonNegative(k, "gravity", gravity, error)) {
    return false;
  }
  if (p.lc1 > l1) return Violation(k, "lc1", FormatShortest(lc1), "0 <= lc1 <= l1", error);
  if (p.lc2 > l2) return Violation(k, "lc2", FormatShortest(lc2), "0 <= lc2 <= l2", error);
  return CheckInHalfOpen(k, "restitution", restitution, 0.0, 1.0, error);
}

PlanarArm::PlanarArm(const PlanarArmParameters& parameters) : p_(parameters.Resolved()) {
  std::string error;
  if (!parameters.IsValid(&error)) throw std::invalid_argument(error);
}

void PlanarArm::CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const {
  const double c2 = std::cos(q(1));
  const double m22 = p_.m2 * p_.lc2 * p_.lc2 + p_.I2;
  const double m12 = p_.m2 * (p_.lc2 * p_.lc2 + p_.l1 * p_.lc2 * c2) + p_.I2;
  const double m11 = p_.m1 * p_.lc1 * p_.lc1 + p_.I1 +
                     p_.m2 * (p_.l1 * p_.l1 + p_.lc2 * p_.lc2 + 2.0 * p_.l1 * p_.lc2 * c2) + p_.I2;
  M->resize(2, 2);
  *M << m11, m12, m12, m22;
}

void PlanarArm::CalcBiasTerm(double /*t*/, const ConstVectorRef& q, const ConstVectorRef& v,
                             Eigen::VectorXd* h) const {
  const double k = p_.m2 * p_.l1 * p_.lc2;
  const double s2 = std::sin(q(1));
  const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
  const double g = p_.gravity;
  h->resize(2);
  (*h)(0) = -k * s2 * (2.0 * v(0) * v(1) + v(1) * v(1)) + (p_.m1 * p_.lc1 + p_.m2 * p_.l1) * g * c1 +
            p_.m2 * p_.lc2 * g * c12;
  (*h)(1) = k * s2 * v(0) * v(0) + p_.m2 * p_.lc2 * g * c12;
}

double PlanarArm::CalcGap(const ConstVectorRef& q) const {
  return p_.l1 * std::sin(q(0)) + p_.l2 * std::sin(q(0) + q(1));
}

void PlanarArm::CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const {
  const double c12 = std::cos(q(0) + q(1));
  W->resize(2);
  *W << p_.l1 * std::cos(q(0)) + p_.l2 * c12, p_.l2 * c12;
}

double PlanarArm::CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const {
  // vᵀ ∂²g_N/∂q² v
  const double w12 = v(0) + v(1);
  return -p_.l1 * std::sin(q(0)) * v(0) * v(0) - p_.l2 * std::sin(q(0) + q(1)) * w12 * w12;
}

Eigen::Vector2d PlanarArm::EndEffector(const Eigen::VectorXd& q) const {
  return {p_.l1 * std::cos(q(0)) + p_.l2 * std::cos(q(0) + q(1)), CalcGap(q)};
}

std::string PlanarArm::Describe() const {
  return "planar_arm(l1 = " + FormatShortest(p_.l1) + ", l2 = " + FormatShortest(p_.l2) + ", m1 = " +
         FormatShortest(p_.m1) + ", m2 = " + FormatShortest(p_.m2) + ", lc1 = " + FormatShortest(p_.lc1) +
         ", lc2 = " + FormatShortest(p_.lc2) + ", I1 = " + FormatShortest(p_.I1) + ", I2 = " +
         FormatShortest(p_.I2) + ", g = " + FormatShortest(p_.gravity) + ", restitution = " +
         FormatShortest(p_.restitution) + ")";
}

}  // namespace hytrack
