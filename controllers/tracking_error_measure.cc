#include "hytrack/controllers/tracking_error_measure.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

TrackingErrorMeasure::TrackingErrorMeasure(std::shared_ptr<const MechanicalModel> model, const Eigen::VectorXd& q_star,
                                           double epsilon)
    : model_(std::move(model)), epsilon_(epsilon), inverse_epsilon_(1.0 / epsilon) {
  if (!model_) throw std::invalid_argument("TrackingErrorMeasure: a model is required");
  if (!(epsilon_ > 0.0 && epsilon_ <= 1.0)) {
    throw std::invalid_argument("TrackingErrorMeasure::epsilon = " + FormatShortest(epsilon_) +
                                ". Violated constraint: 0 < epsilon <= 1.");
  }
  if (q_star.size() != model_->num_dofs()) {
    throw std::invalid_argument("TrackingErrorMeasure::q_star = " + FormatVector(q_star) + ". Violated constraint: n = " +
                                std::to_string(model_->num_dofs()) + " entries.");
  }
  Eigen::RowVectorXd W;
  p_star_ = Projection(q_star, &W);
  if (model_->num_dofs() == 1 && model_->HasLinearConstraint()) {
    scalar_ = true;
    w_ = W(0);
    c_ = -model_->CalcGap(Eigen::VectorXd::Zero(1));
  }
}

Eigen::MatrixXd TrackingErrorMeasure::Projection(const ConstVectorRef& q, Eigen::RowVectorXd* W) const {
  Eigen::MatrixXd M;
  model_->CalcMassMatrix(q, &M);
  model_->CalcGapJacobian(q, W);
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("TrackingErrorMeasure: M(q) is not positive definite at q = " + FormatVector(q));
  }
  const Eigen::VectorXd m_inv_wt = llt.solve(W->transpose());
  const double w_m_inv_wt = W->dot(m_inv_wt);
  if (!(w_m_inv_wt > 0.0)) {
    throw std::invalid_argument("TrackingErrorMeasure: W(q) = 0 at q = " + FormatVector(q));
  }
  const Eigen::Index n = q.size();
  return Eigen::MatrixXd::Identity(n, n) - (m_inv_wt / w_m_inv_wt) * (*W);
}

Eigen::VectorXd TrackingErrorMeasure::Coordinates(const ConstVectorRef& q, const ConstVectorRef& v) const {
  const Eigen::Index n = q.size();
  Eigen::RowVectorXd W;
  const Eigen::MatrixXd P = Projection(q, &W);
  const double gamma = W.dot(v);
  const double alpha = gamma > 0.0 ? 1.0 / epsilon_ : 1.0;  // as α of (4), on the normal velocity
  Eigen::VectorXd phi(2 * n + 2);
  phi << p_star_ * q, model_->CalcGap(q), P * v, alpha * gamma;
  return phi;
}

Eigen::VectorXd TrackingErrorMeasure::Mirror(const Eigen::VectorXd& phi) const {
  Eigen::VectorXd m = phi;
  const Eigen::Index n = (phi.size() - 2) / 2;
  m(n) = -m(n);
  m(2 * n + 1) = -m(2 * n + 1);
  return m;
}

double TrackingErrorMeasure::JumpInvarianceDefect(const Eigen::VectorXd& q_star, int samples, unsigned seed) const {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const Eigen::Index n = q_star.size();
  auto random = [&](double scale) {
    Eigen::VectorXd x(n);
    for (Eigen::Index i = 0; i < n; ++i) x(i) = scale * normal(rng);
    return x;
  };
  // A state on the constraint near q*, moving into it.
  auto on_constraint = [&](Eigen::VectorXd* q, Eigen::VectorXd* v) {
    *q = q_star + random(0.1);
    *v = random(1.0);
    ProjectToImpactState(*model_, q, v);
  };
  double worst = 0.0;
  auto change = [&](double before, double after) {
    worst = std::max(worst, std::abs(after - before) / std::max(1.0, before));
  };
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd xq, xv, rq, rv;
    on_constraint(&xq, &xv);
    on_constraint(&rq, &rv);
    const Eigen::VectorXd oq = q_star + random(0.1), ov = random(1.0);
    const Eigen::VectorXd x_post = ApplyImpactLaw(*model_, xq, xv, epsilon_).v_post;
    const Eigen::VectorXd r_post = ApplyImpactLaw(*model_, rq, rv, epsilon_).v_post;
    change(Distance(oq, ov, xq, xv), Distance(oq, ov, xq, x_post));
    change(Distance(rq, rv, oq, ov), Distance(rq, r_post, oq, ov));
    change(Distance(rq, rv, xq, xv), Distance(rq, r_post, xq, x_post));
  }
  return worst;
}

double TrackingErrorMeasure::SquaredDistance(const ConstVectorRef& r_q, const ConstVectorRef& r_v,
                                             const ConstVectorRef& x_q, const ConstVectorRef& x_v) const {
  if (scalar_) return SquaredDistanceOfScalars(r_q(0), r_v(0), x_q(0), x_v(0));
  const Eigen::VectorXd px = Coordinates(x_q, x_v), pr = Coordinates(r_q, r_v);
  return std::min((px - pr).squaredNorm(), (px - Mirror(pr)).squaredNorm());  // (5) in n DOF
}

double TrackingErrorMeasure::Distance(const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& x_q,
                                      const ConstVectorRef& x_v) const {
  return std::sqrt(SquaredDistance(r_q, r_v, x_q, x_v));
}

}  // namespace hytrack
