#include "hytrack/controllers/dissipative_tracking_law.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/controllers/law_vector.h"
#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

// |e|²_P of a stacked (e_q, e_v).
double Norm2(const Eigen::MatrixXd& P, const LawStateVector& e) {
  LawStateVector pe;
  pe.noalias() = P * e;
  return e.dot(pe);
}

// 2 eᵀ P ė.
double Rate(const Eigen::MatrixXd& P, const LawStateVector& e, const LawStateVector& de) {
  LawStateVector pde;
  pde.noalias() = P * de;
  return 2.0 * e.dot(pde);
}

double Norm2(const Eigen::Matrix2d& P, double e0, double e1) {
  return P(0, 0) * e0 * e0 + (P(0, 1) + P(1, 0)) * e0 * e1 + P(1, 1) * e1 * e1;
}

double Rate(const Eigen::Matrix2d& P, double e0, double e1, double d0, double d1) {
  return 2.0 * (e0 * (P(0, 0) * d0 + P(0, 1) * d1) + e1 * (P(1, 0) * d0 + P(1, 1) * d1));
}

}  // namespace

DissipativeTrackingLaw::DissipativeTrackingLaw(Eigen::MatrixXd kp, Eigen::MatrixXd kd, Eigen::MatrixXd P,
                                               double restitution, ImpactLinearization impact, std::string name,
                                               ModeBFeedforward mode_b)
    : kp_(std::move(kp)), kd_(std::move(kd)), P_(std::move(P)), restitution_(restitution), impact_(std::move(impact)),
      name_(std::move(name)), mode_b_(mode_b) {
  const long n = impact_.q_star.size();
  auto fail = [&](const std::string& what, const std::string& rule) {
    throw std::invalid_argument("law '" + name_ + "': " + what + ". Violated constraint: " + rule + ".");
  };
  auto size = [](const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); };
  if (n == 0 || impact_.normal.rows() != n) fail("the impact linearisation", "one of the model's n DOF");
  if (kp_.rows() != n || kp_.cols() != n || kd_.rows() != n || kd_.cols() != n) {
    fail("K_p = " + size(kp_) + ", K_d = " + size(kd_), "both n x n, n = " + std::to_string(n));
  }
  if (P_.rows() != 2 * n || P_.cols() != 2 * n) fail("P = " + size(P_), "2n x 2n = " + std::to_string(2 * n) + " x " + std::to_string(2 * n));
  if (!kp_.allFinite() || !kd_.allFinite() || !P_.allFinite()) fail("K_p, K_d, P", "finite");
  if ((P_ - P_.transpose()).norm() > 1e-12 * std::max(1.0, P_.norm())) fail("P", "symmetric");
  if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P_).eigenvalues().minCoeff() <= 0.0) fail("P", "positive definite");
  if (!(restitution_ > 0.0 && restitution_ <= 1.0)) fail("restitution = " + FormatShortest(restitution_), "in (0, 1]");
  pi_ = impact_.Pi(restitution_);
  pi_inverse_ = impact_.Pi(1.0 / restitution_);
  pi_b_ = mode_b_ == ModeBFeedforward::kCorrected ? pi_inverse_ : impact_.Pi(1.0);
  if (n == 1) {
    scalar_ = true;
    q_star_ = impact_.q_star(0);
    w_star_ = impact_.w_star(0);
    pi1_ = pi_(0, 0);
    pi1_inverse_ = pi_inverse_(0, 0);
    pi1_b_ = pi_b_(0, 0);
    p2_ = P_;
  }
}

DissipativeTrackingLaw::DissipativeTrackingLaw(const ControllerGains& gains, ImpactLinearization impact,
                                               std::string name, ModeBFeedforward mode_b)
    : DissipativeTrackingLaw(gains.kp, gains.kd, gains.P, gains.restitution, std::move(impact), std::move(name),
                             mode_b) {}

Eigen::MatrixXd DissipativeTrackingLaw::KroneckerP(const Eigen::Matrix2d& p2, const Eigen::MatrixXd& m_star) {
  const long n = m_star.rows();
  Eigen::MatrixXd P(2 * n, 2 * n);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) P.block(i * n, j * n, n, n) = p2(i, j) * m_star;
  }
  return P;
}

void DissipativeTrackingLaw::Target(int mode, const ConstVectorRef& r_q, const ConstVectorRef& r_v,
                                    const ConstVectorRef& r_a, Eigen::VectorXd* q, Eigen::VectorXd* v,
                                    Eigen::VectorXd* a) const {
  if (mode == kModeA) {
    *q = r_q;
    *v = r_v;
    *a = r_a;
    return;
  }
  const Eigen::MatrixXd& map = mode == kModeB ? pi_inverse_ : pi_;
  *q = impact_.q_star + map * (r_q - impact_.q_star);
  *v = map * r_v;
  *a = (mode == kModeB ? pi_b_ : pi_) * r_a;
}

Eigen::Vector3d DissipativeTrackingLaw::LyapunovFunctions(const ConstVectorRef& r_q, const ConstVectorRef& r_v,
                                                          const ConstVectorRef& x_q, const ConstVectorRef& x_v) const {
  if (scalar_) return ScalarLyapunov(r_q(0), r_v(0), x_q(0), x_v(0));
  const Eigen::Index n = r_q.size();
  LawStateVector e(2 * n);
  e << x_q - r_q, x_v - r_v;
  const double va = Norm2(P_, e);
  const LawVector rs = r_q - impact_.q_star, xs = x_q - impact_.q_star;
  LawVector m1, m2;
  m1.noalias() = pi_inverse_ * rs;
  m2.noalias() = pi_inverse_ * r_v;
  e << xs - m1, x_v - m2;  // x − G⁻¹ r
  const double vb = Norm2(P_, e);
  m1.noalias() = pi_inverse_ * xs;
  m2.noalias() = pi_inverse_ * x_v;
  e << m1 - rs, m2 - r_v;  // G⁻¹ x − r
  const double vc = Norm2(P_, e);
  return Eigen::Vector3d(va, vb, vc);
}

Eigen::Vector3d DissipativeTrackingLaw::ScalarLyapunov(double rq, double rv, double xq, double xv) const {
  const double rs = rq - q_star_, xs = xq - q_star_;
  const double va = Norm2(p2_, xq - rq, xv - rv);
  const double vb = Norm2(p2_, xs - pi1_inverse_ * rs, xv - pi1_inverse_ * rv);  // x − G⁻¹ r
  const double vc = Norm2(p2_, pi1_inverse_ * xs - rs, pi1_inverse_ * xv - rv);  // G⁻¹ x − r
  return Eigen::Vector3d(va, vb, vc);
}

double DissipativeTrackingLaw::TheoremTwoLyapunov(const ConstVectorRef& r_q, const ConstVectorRef& r_v,
                                                  const ConstVectorRef& x_q, const ConstVectorRef& x_v) const {
  const Eigen::Vector3d v = LyapunovFunctions(r_q, r_v, x_q, x_v);
  const double gamma = scalar_ ? w_star_ * r_v(0) : impact_.w_star.dot(r_v);
  return std::min(v(0), gamma >= 0.0 ? v(1) : v(2));
}

void DissipativeTrackingLaw::SwitchingFunctions(const LawInput& in, double* s) const {
  const Eigen::Vector3d v = scalar_ ? ScalarLyapunov(in.r_q(0), in.r_v(0), in.q(0), in.v(0))
                                    : LyapunovFunctions(in.r_q, in.r_v, in.q, in.v);
  s[0] = scalar_ ? w_star_ * in.r_v(0) : impact_.w_star.dot(in.r_v);  // γ_r
  s[1] = v(1) - v(0);
  s[2] = v(2) - v(0);
}

bool DissipativeTrackingLaw::SwitchingValuesAndRates(const LawInput& in, const ConstVectorRef& a, double* s,
                                                     double* s_dot) const {
  if (!scalar_) {
    SwitchingFunctions(in, s);
    return SwitchingRates(in, a, s_dot);
  }
  // The scalar paths of SwitchingFunctions() and SwitchingRates(), sharing the errors (the same
  // operations in the same order, so the same numbers).
  const double rq = in.r_q(0), rv = in.r_v(0), ra = in.r_a(0), xq = in.q(0), xv = in.v(0), xa = a(0);
  const double rs = rq - q_star_, xs = xq - q_star_, m = pi1_inverse_;
  const double va = Norm2(p2_, xq - rq, xv - rv);
  s[0] = w_star_ * rv;
  s[1] = Norm2(p2_, xs - m * rs, xv - m * rv) - va;
  s[2] = Norm2(p2_, m * xs - rs, m * xv - rv) - va;
  const double da = Rate(p2_, xq - rq, xv - rv, xv - rv, xa - ra);
  s_dot[0] = w_star_ * ra;
  s_dot[1] = Rate(p2_, xs - m * rs, xv - m * rv, xv - m * rv, xa - m * ra) - da;
  s_dot[2] = Rate(p2_, m * xs - rs, m * xv - rv, m * xv - rv, m * xa - ra) - da;
  return true;
}

bool DissipativeTrackingLaw::SwitchingRates(const LawInput& in, const ConstVectorRef& a, double* s_dot) const {
  if (scalar_) {
    const double rq = in.r_q(0), rv = in.r_v(0), ra = in.r_a(0), xq = in.q(0), xv = in.v(0), xa = a(0);
    const double rs = rq - q_star_, xs = xq - q_star_, m = pi1_inverse_;
    const double va = Rate(p2_, xq - rq, xv - rv, xv - rv, xa - ra);
    const double vb = Rate(p2_, xs - m * rs, xv - m * rv, xv - m * rv, xa - m * ra);
    const double vc = Rate(p2_, m * xs - rs, m * xv - rv, m * xv - rv, m * xa - ra);
    s_dot[0] = w_star_ * ra;
    s_dot[1] = vb - va;
    s_dot[2] = vc - va;
    return true;
  }
  const Eigen::Index n = in.q.size();
  LawStateVector e(2 * n), de(2 * n);
  e << in.q - in.r_q, in.v - in.r_v;
  de << in.v - in.r_v, a - in.r_a;
  const double va = Rate(P_, e, de);
  const LawVector rs = in.r_q - impact_.q_star, xs = in.q - impact_.q_star;
  LawVector m1, m2, m3;
  m1.noalias() = pi_inverse_ * rs;
  m2.noalias() = pi_inverse_ * in.r_v;
  m3.noalias() = pi_inverse_ * in.r_a;
  e << xs - m1, in.v - m2;  // x − G⁻¹ r
  de << in.v - m2, a - m3;
  const double vb = Rate(P_, e, de);
  m1.noalias() = pi_inverse_ * xs;
  m2.noalias() = pi_inverse_ * in.v;
  m3.noalias() = pi_inverse_ * a;
  e << m1 - rs, m2 - in.r_v;  // G⁻¹ x − r
  de << m2 - in.r_v, m3 - in.r_a;
  const double vc = Rate(P_, e, de);
  s_dot[0] = impact_.w_star.dot(in.r_a);
  s_dot[1] = vb - va;
  s_dot[2] = vc - va;
  return true;
}

int DissipativeTrackingLaw::ModeFromSigns(const int* signs) const {
  if (signs[0] >= 0) return signs[1] >= 0 ? kModeA : kModeB;
  return signs[2] >= 0 ? kModeA : kModeC;
}

bool DissipativeTrackingLaw::Watches(int i, const int* signs) const {
  if (i == 0) return true;  // the sign of γ_r always matters
  return i == 1 ? signs[0] >= 0 : signs[0] < 0;
}

void DissipativeTrackingLaw::Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const {
  if (scalar_) {
    if (mode == kModeA) {
      u(0) = ComputedTorque1(in, kp_(0, 0), kd_(0, 0), in.r_q(0), in.r_v(0), in.r_a(0));
      return;
    }
    const double m = mode == kModeB ? pi1_inverse_ : pi1_, ma = mode == kModeB ? pi1_b_ : pi1_;
    const double q = q_star_ + m * (in.r_q(0) - q_star_), v = m * in.r_v(0), a = ma * in.r_a(0);
    u(0) = ComputedTorque1(in, kp_(0, 0), kd_(0, 0), q, v, a);
    return;
  }
  if (mode == kModeA) return ComputedTorque(in, kp_, kd_, in.r_q, in.r_v, in.r_a, true, u);
  const Eigen::MatrixXd& map = mode == kModeB ? pi_inverse_ : pi_;
  const LawVector rs = in.r_q - impact_.q_star;
  LawVector q = impact_.q_star, v, a;
  q.noalias() += map * rs;
  v.noalias() = map * in.r_v;
  a.noalias() = (mode == kModeB ? pi_b_ : pi_) * in.r_a;
  ComputedTorque(in, kp_, kd_, q, v, a, true, u);
}

double DissipativeTrackingLaw::Lyapunov(const LawInput& in, int mode) const {
  const Eigen::Vector3d v = scalar_ ? ScalarLyapunov(in.r_q(0), in.r_v(0), in.q(0), in.v(0))
                                    : LyapunovFunctions(in.r_q, in.r_v, in.q, in.v);
  return v(std::clamp(mode, 0, 2));
}

}  // namespace hytrack
