#include "hytrack/solver/reference_flow.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hytrack/solver/affine_flow_probes.h"

namespace hytrack {
namespace {

using affine_flow::CheckDirection;
using affine_flow::kAffineTolerance;
using affine_flow::kEps;
constexpr int kMaxTerms = 48;

}  // namespace

bool ReferenceFlow::Start(double t0, const Eigen::VectorXd& r0, const Field& field) {
  knots_.clear();
  const Eigen::Index m = r0.size();
  const Eigen::VectorXd f0 = field(r0);
  Eigen::VectorXd scale(m), probe(m);
  a_.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    scale(i) = std::max(1.0, std::abs(r0(i)));
    Eigen::VectorXd r = r0;
    r(i) += scale(i);
    a_.col(i) = (field(r) - f0) / scale(i);
    probe(i) = r0(i) + CheckDirection(static_cast<int>(i)) * scale(i);
  }
  b_ = f0 - a_ * r0;
  // The check: F at a further state against A r + b (AffineFlowIntegrator's probe direction).
  const Eigen::VectorXd f = field(probe);
  const Eigen::VectorXd predicted = a_ * probe + b_;
  for (Eigen::Index j = 0; j < m; ++j) {
    const double size = std::abs(b_(j)) + std::abs(f0(j)) + a_.row(j).cwiseAbs().dot(scale);
    if (!std::isfinite(f(j)) || !std::isfinite(predicted(j)) ||
        std::abs(f(j) - predicted(j)) > kAffineTolerance * std::max(size, 1.0)) {
      return false;
    }
  }
  const double norm = a_.cwiseAbs().rowwise().sum().maxCoeff();
  h_max_ = norm > 0.0 ? 0.5 / norm : std::numeric_limits<double>::infinity();
  t0_ = t0;
  knots_.push_back(r0);
  polynomial_ = (a_ * a_).isZero(0.0);
  c1_ = a_ * r0 + b_;
  c2_ = a_ * c1_ / 2.0;
  return true;
}

Eigen::VectorXd ReferenceFlow::Advance(const Eigen::VectorXd& z, double tau) const {
  Eigen::VectorXd c = a_ * z + b_;  // c_1
  Eigen::VectorXd sum = z + c * tau;
  double power = tau, largest = std::max(z.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff() * std::abs(tau));
  int small_in_a_row = 0;
  for (int k = 1; k + 1 < kMaxTerms; ++k) {
    c = a_ * c / static_cast<double>(k + 1);
    power *= tau;
    const Eigen::VectorXd term = c * power;
    sum += term;
    const double size = term.cwiseAbs().maxCoeff();
    largest = std::max(largest, size);
    // Two negligible terms in a row, as in AffineFlowIntegrator::Expand.
    small_in_a_row = size <= 0.25 * kEps * largest ? small_in_a_row + 1 : 0;
    if (small_in_a_row == 2) break;
  }
  return sum;
}

Eigen::VectorXd ReferenceFlow::At(double t) const {
  const double dt = t - t0_;
  if (polynomial_) return knots_.front() + c1_ * dt + c2_ * (dt * dt);
  if (!(dt > 0.0) || !std::isfinite(h_max_)) return Advance(knots_.front(), dt);
  const auto k = static_cast<std::size_t>(std::floor(dt / h_max_));
  while (knots_.size() <= k) knots_.push_back(Advance(knots_.back(), h_max_));
  return Advance(knots_[k], dt - static_cast<double>(k) * h_max_);
}

}  // namespace hytrack
