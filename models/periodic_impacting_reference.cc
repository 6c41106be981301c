#include "hytrack/models/periodic_impacting_reference.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

bool PeriodicReferenceOptions::IsValid(int n, std::string* error) const {
  const char* k = "PeriodicReferenceOptions";
  if (q_impact.size() != n) {
    return Violation(k, "q_impact", "a vector of length " + std::to_string(q_impact.size()), "length n = " + std::to_string(n), error);
  }
  if (v_pre.size() != n) {
    return Violation(k, "v_pre", "a vector of length " + std::to_string(v_pre.size()), "length n = " + std::to_string(n), error);
  }
  if (!q_impact.allFinite() || !v_pre.allFinite()) return Violation(k, "q_impact, v_pre", "non-finite", "finite", error);
  if (!CheckPositive(k, "period", period, error) || !CheckFinite(k, "t0", t0, error)) return false;
  if (samples < 100) return Violation(k, "samples", std::to_string(samples), "samples >= 100", error);
  return true;
}

PeriodicImpactingReference::PeriodicImpactingReference(std::shared_ptr<const MechanicalModel> model,
                                                       const PeriodicReferenceOptions& options)
    : model_(std::move(model)), options_(options) {
  if (!model_) throw std::invalid_argument("PeriodicImpactingReference: no model");
  const int n = model_->num_dofs();
  std::string error;
  if (!options_.IsValid(n, &error)) throw std::invalid_argument(error);
  const Eigen::VectorXd& q = options_.q_impact;
  const double gap = model_->CalcGap(q);
  if (std::fabs(gap) > 1e-9) {
    throw std::invalid_argument("PeriodicReferenceOptions::q_impact = " + FormatVector(q) +
                                ". Violated constraint: on the constraint, |g_N(q*)| <= 1e-9 (it is " +
                                FormatShortest(gap) + ")");
  }
  Eigen::RowVectorXd W;
  model_->CalcGapJacobian(q, &W);
  const double gamma = W.dot(options_.v_pre);
  if (!(gamma < 0.0)) {
    throw std::invalid_argument("PeriodicReferenceOptions::v_pre = " + FormatVector(options_.v_pre) +
                                ". Violated constraint: moving into the constraint at the impact, W v- < 0 (it is " +
                                FormatShortest(gamma) + ")");
  }
  v_post_ = ApplyImpactLaw(*model_, q, options_.v_pre, model_->restitution()).v_post;
  // End accelerations of the unforced model, so that u_ff = 0 at the impacts.
  const Eigen::VectorXd no_input = Eigen::VectorXd::Zero(model_->num_inputs());
  const Eigen::VectorXd a0 = hytrack::Acceleration(*model_, options_.t0, q, v_post_, no_input, false);
  const Eigen::VectorXd a1 = hytrack::Acceleration(*model_, options_.t0 + options_.period, q, options_.v_pre, no_input, false);
  // The quintic through q(0) = q(T) = q*, q̇(0) = v⁺, q̇(T) = v⁻, q̈(0) = a0, q̈(T) = a1.
  const double T = options_.period;
  Eigen::Matrix<double, 6, 6> A;
  A << 1, 0, 0, 0, 0, 0,                                          // q(0)
      0, 1, 0, 0, 0, 0,                                           // q̇(0)
      0, 0, 2, 0, 0, 0,                                           // q̈(0)
      1, T, T * T, std::pow(T, 3), std::pow(T, 4), std::pow(T, 5),  // q(T)
      0, 1, 2 * T, 3 * T * T, 4 * std::pow(T, 3), 5 * std::pow(T, 4),
      0, 0, 2, 6 * T, 12 * T * T, 20 * std::pow(T, 3);
  const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
  coefficients_.resize(n, 6);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 6, 1> b;
    b << q(i), v_post_(i), a0(i), q(i), options_.v_pre(i), a1(i);
    coefficients_.row(i) = lu.solve(b).transpose();
  }
  // The flight stays off the constraint on (0, T). The gap is 0 at both ends and rises from the
  // first (γ⁺ > 0) and falls into the second (γ⁻ < 0), so a touch shows as a sample ≤ 0 or as an
  // interior local minimum of the samples that golden-section refinement takes to ≤ 0.
  const int m = options_.samples;
  std::vector<double> g(static_cast<std::size_t>(m + 1));
  Eigen::VectorXd qq, vv, aa;
  for (int k = 0; k <= m; ++k) {
    Flight(T * k / m, &qq, &vv, &aa);
    g[static_cast<std::size_t>(k)] = model_->CalcGap(qq);
  }
  g.front() = g.back() = 0.0;
  min_gap_ = std::numeric_limits<double>::infinity();
  min_gap_time_ = 0.5 * T;
  auto gap_at = [&](double tau) {
    Flight(tau, &qq, &vv, &aa);
    return model_->CalcGap(qq);
  };
  for (int k = 1; k < m; ++k) {
    const double gk = g[static_cast<std::size_t>(k)];
    if (gk <= 0.0) {
      min_gap_ = gk;
      min_gap_time_ = T * k / m;
      break;
    }
    if (k < 2 || k > m - 2 || gk > g[static_cast<std::size_t>(k - 1)] || gk > g[static_cast<std::size_t>(k + 1)]) continue;
    double lo = T * (k - 1) / m, hi = T * (k + 1) / m;  // golden section on the bracket
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 60; ++it) {
      const double x = hi - phi * (hi - lo), y = lo + phi * (hi - lo);
      if (gap_at(x) < gap_at(y)) {
        hi = y;
      } else {
        lo = x;
      }
    }
    const double tau = 0.5 * (lo + hi), value = std::min(gk, gap_at(tau));
    if (value < min_gap_) {
      min_gap_ = value;
      min_gap_time_ = tau;
    }
  }
  if (!(min_gap_ > 0.0)) {
    throw std::invalid_argument("PeriodicReferenceOptions::period = " + FormatShortest(options_.period) +
                                ". Violated constraint: the flight between impacts stays off the constraint, g_N > 0 on "
                                "(0, period) (it touches the constraint at tau = " + FormatShortest(min_gap_time_) +
                                " s after the impact, g_N = " + FormatShortest(min_gap_) +
                                "); give a larger |W v-|, a shorter period or another q*");
  }
}

double PeriodicImpactingReference::Tau(double t) const {
  const double T = options_.period;
  double tau = std::fmod(t - options_.t0, T);
  if (tau < 0.0) tau += T;
  return tau;
}

void PeriodicImpactingReference::Flight(double tau, Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const {
  const Eigen::Index n = coefficients_.rows();
  q->resize(n);
  v->resize(n);
  if (a != nullptr) a->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto c = coefficients_.row(i);
    // Horner for the quintic and its derivatives.
    (*q)(i) = ((((c(5) * tau + c(4)) * tau + c(3)) * tau + c(2)) * tau + c(1)) * tau + c(0);
    (*v)(i) = (((5 * c(5) * tau + 4 * c(4)) * tau + 3 * c(3)) * tau + 2 * c(2)) * tau + c(1);
    if (a != nullptr) (*a)(i) = ((20 * c(5) * tau + 12 * c(4)) * tau + 6 * c(3)) * tau + 2 * c(2);
  }
}

long PeriodicImpactingReference::FlightAt(double t) const {
  const double k = std::floor((t - options_.t0) / options_.period);
  // Rounding may put an impact time itself a flight early: the flight that ends there is over.
  long flight = static_cast<long>(k);
  if (t >= ImpactTime(flight)) ++flight;
  return flight;
}

void PeriodicImpactingReference::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  Eigen::VectorXd a;
  Flight(Tau(t), q, v, &a);
}

void PeriodicImpactingReference::EvaluateBefore(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  Eigen::VectorXd a;
  const double tau = Tau(t);
  Flight(tau == 0.0 ? options_.period : tau, q, v, &a);
}

Eigen::VectorXd PeriodicImpactingReference::Acceleration(double t) const {
  Eigen::VectorXd q, v, a;
  Flight(Tau(t), &q, &v, &a);
  return a;
}

Eigen::VectorXd PeriodicImpactingReference::Feedforward(double t) const {
  Eigen::VectorXd q, v, a;
  Flight(Tau(t), &q, &v, &a);
  Eigen::MatrixXd M;
  Eigen::VectorXd h;
  model_->CalcMassMatrix(q, &M);
  model_->CalcBiasTerm(t, q, v, &h);
  return M * a + h;
}

std::string PeriodicImpactingReference::Describe() const {
  return "periodic impacting reference (period " + FormatShortest(options_.period) + " s, min g_N " +
         FormatShortest(min_gap_) + " at tau = " + FormatShortest(min_gap_time_) + " s)";
}

}  // namespace hytrack
