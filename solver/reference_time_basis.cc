#include "hytrack/solver/reference_time_basis.h"

#include <cmath>

namespace hytrack {

// A flight is q(τ) = Σ c_k τ^k = Σ c_k T^k z_k, so v = Σ k c_k T^(k−1) z_{k−1} and
// q̈ = Σ k (k − 1) c_k T^(k−2) z_{k−2}.
ReferenceTimeBasis::ReferenceTimeBasis(const PeriodicImpactingReference& reference)
    : t0_(reference.options().t0), period_(reference.options().period) {
  const Eigen::MatrixXd& c = reference.coefficients();
  const double T = period_;
  q_ = v_ = a_ = Eigen::MatrixXd::Zero(c.rows(), kSize);
  for (int k = 0; k < kSize; ++k) {
    q_.col(k) = c.col(k) * std::pow(T, k);
    if (k >= 1) v_.col(k - 1) = c.col(k) * (k * std::pow(T, k - 1));
    if (k >= 2) a_.col(k - 2) = c.col(k) * (k * (k - 1) * std::pow(T, k - 2));
  }
}

void ReferenceTimeBasis::Evaluate(const double* z, Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const {
  const Eigen::Map<const Eigen::VectorXd> basis(z, kSize);
  *q = q_ * basis;
  *v = v_ * basis;
  *a = a_ * basis;
}

void ReferenceTimeBasis::Set(double t, long flight, double* z) const {
  const double s = (t - t0_ - static_cast<double>(flight) * period_) / period_;
  double power = 1.0;
  for (int k = 0; k < kSize; ++k, power *= s) z[k] = power;
}

void ReferenceTimeBasis::Derivative(const double* z, double* dz) const {
  dz[0] = 0.0;
  for (int k = 1; k < kSize; ++k) dz[k] = k * z[k - 1] / period_;
}

}  // namespace hytrack
