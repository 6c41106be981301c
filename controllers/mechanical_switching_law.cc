#include "hytrack/controllers/mechanical_switching_law.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "hytrack/models/validation.h"

namespace hytrack {

MechanicalSwitchingLaw::MechanicalSwitchingLaw(Eigen::MatrixXd kp, Eigen::MatrixXd kd, Eigen::MatrixXd P,
                                               double restitution, ImpactLinearization impact, std::string name)
    : kp_(std::move(kp)), kd_(std::move(kd)), P_(std::move(P)), restitution_(restitution), impact_(std::move(impact)),
      name_(std::move(name)) {
  const long n = impact_.q_star.size();
  auto fail = [&](const std::string& what, const std::string& rule) {
    throw std::invalid_argument("MechanicalSwitchingLaw '" + name_ + "': " + what + ". Violated constraint: " + rule + ".");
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
}

Eigen::MatrixXd MechanicalSwitchingLaw::KroneckerP(const Eigen::Matrix2d& p2, const Eigen::MatrixXd& m_star) {
  const long n = m_star.rows();
  Eigen::MatrixXd P(2 * n, 2 * n);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) P.block(i * n, j * n, n, n) = p2(i, j) * m_star;
  }
  return P;
}

void MechanicalSwitchingLaw::Target(int mode, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                                    const Eigen::VectorXd& r_a, Eigen::VectorXd* q, Eigen::VectorXd* v,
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
  *a = map * r_a;
}

Eigen::Vector3d MechanicalSwitchingLaw::LyapunovFunctions(const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                                                          const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v) const {
  const long n = r_q.size();
  Eigen::VectorXd e(2 * n);
  e << x_q - r_q, x_v - r_v;
  const double va = Norm2(e);
  const Eigen::VectorXd rq_star = r_q - impact_.q_star, xq_star = x_q - impact_.q_star;
  e << xq_star - pi_inverse_ * rq_star, x_v - pi_inverse_ * r_v;  // x − G⁻¹ r
  const double vb = Norm2(e);
  e << pi_inverse_ * xq_star - rq_star, pi_inverse_ * x_v - r_v;  // G⁻¹ x − r
  const double vc = Norm2(e);
  return Eigen::Vector3d(va, vb, vc);
}

void MechanicalSwitchingLaw::SwitchingFunctions(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& r_q,
                                                const Eigen::VectorXd& r_v, const Eigen::VectorXd& x_q,
                                                const Eigen::VectorXd& x_v, double* s) const {
  const Eigen::Vector3d v = LyapunovFunctions(r_q, r_v, x_q, x_v);
  s[0] = impact_.w_star.dot(r_v);  // γ_r
  s[1] = v(1) - v(0);
  s[2] = v(2) - v(0);
}

bool MechanicalSwitchingLaw::SwitchingRates(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& r_q,
                                            const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                            const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v,
                                            const Eigen::VectorXd& x_a, double* s_dot) const {
  const long n = r_q.size();
  Eigen::VectorXd e(2 * n), de(2 * n);
  auto rate = [&] { return 2.0 * e.dot(P_ * de); };
  e << x_q - r_q, x_v - r_v;
  de << x_v - r_v, x_a - r_a;
  const double va = rate();
  const Eigen::VectorXd rq_star = r_q - impact_.q_star, xq_star = x_q - impact_.q_star;
  e << xq_star - pi_inverse_ * rq_star, x_v - pi_inverse_ * r_v;  // x − G⁻¹ r
  de << x_v - pi_inverse_ * r_v, x_a - pi_inverse_ * r_a;
  const double vb = rate();
  e << pi_inverse_ * xq_star - rq_star, pi_inverse_ * x_v - r_v;  // G⁻¹ x − r
  de << pi_inverse_ * x_v - r_v, pi_inverse_ * x_a - r_a;
  const double vc = rate();
  s_dot[0] = impact_.w_star.dot(r_a);
  s_dot[1] = vb - va;
  s_dot[2] = vc - va;
  return true;
}

int MechanicalSwitchingLaw::ModeFromSigns(const int* signs) const {
  if (signs[0] > 0) return signs[1] < 0 ? kModeB : kModeA;
  return signs[2] < 0 ? kModeC : kModeA;
}

Eigen::VectorXd MechanicalSwitchingLaw::Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                                const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                                const PlantTerms& x) const {
  double s[3];
  SwitchingFunctions(model, t, r_q, r_v, x.q, x.v, s);
  const int signs[3] = {s[0] >= 0.0 ? 1 : -1, s[1] >= 0.0 ? 1 : -1, s[2] >= 0.0 ? 1 : -1};
  return ControlInMode(model, t, r_q, r_v, r_a, x, ModeFromSigns(signs));
}

Eigen::VectorXd MechanicalSwitchingLaw::ControlInMode(const MechanicalModel& /*model*/, double /*t*/,
                                                      const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                                                      const Eigen::VectorXd& r_a, const PlantTerms& x, int mode) const {
  if (x.q.size() != kp_.rows()) {
    throw std::invalid_argument("MechanicalSwitchingLaw '" + name_ + "': gains for n = " + std::to_string(kp_.rows()) +
                                ", a model with n = " + std::to_string(x.q.size()));
  }
  Eigen::VectorXd q, v, a;
  Target(mode, r_q, r_v, r_a, &q, &v, &a);
  return x.M * (a - kp_ * (x.q - q) - kd_ * (x.v - v)) + x.h;
}

double MechanicalSwitchingLaw::Lyapunov(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& r_q,
                                        const Eigen::VectorXd& r_v, const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v,
                                        int mode) const {
  return LyapunovFunctions(r_q, r_v, x_q, x_v)(mode);
}

}  // namespace hytrack
