#include "hytrack/controllers/computed_torque_pd.h"

#include <stdexcept>
#include <utility>

#include "hytrack/controllers/law_vector.h"

namespace hytrack {

void ComputedTorque(const LawInput& in, const Eigen::MatrixXd& kp, const Eigen::MatrixXd& kd,
                    const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& a,
                    bool velocity_feedback, Eigen::Ref<Eigen::VectorXd> u) {
  const Eigen::Index n = in.q.size();
  if (kp.rows() != n) {
    throw std::invalid_argument("computed-torque law: gains for n = " + std::to_string(kp.rows()) +
                                ", a model with n = " + std::to_string(n));
  }
  if (n == 1) {  // the paper's plant: scalars, no loops
    const double feedback = velocity_feedback ? kd(0, 0) * (in.v(0) - v(0)) : 0.0;
    u(0) = in.M(0, 0) * (a(0) - kp(0, 0) * (in.q(0) - q(0)) - feedback) + in.h(0);
    return;
  }
  LawVector command = a;
  LawVector e = in.q - q;
  command.noalias() -= kp * e;
  if (velocity_feedback) {
    e = in.v - v;
    command.noalias() -= kd * e;
  }
  u.noalias() = in.M * command;
  u += in.h;
}

ComputedTorquePd::ComputedTorquePd(Eigen::MatrixXd kp, Eigen::MatrixXd kd, double restitution)
    : kp_(std::move(kp)), kd_(std::move(kd)), restitution_(restitution) {
  auto size = [](const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); };
  if (kp_.rows() == 0 || kp_.rows() != kp_.cols() || kd_.rows() != kd_.cols() || kp_.rows() != kd_.rows()) {
    throw std::invalid_argument("ComputedTorquePd: K_p = " + size(kp_) + ", K_d = " + size(kd_) +
                                ". Violated constraint: both n x n with the same n.");
  }
  if (!kp_.allFinite() || !kd_.allFinite()) {
    throw std::invalid_argument("ComputedTorquePd: K_p, K_d. Violated constraint: finite.");
  }
}

ComputedTorquePd::ComputedTorquePd(const ControllerGains& gains)
    : ComputedTorquePd(gains.kp, gains.kd, gains.restitution) {}

ComputedTorquePd ComputedTorquePd::Diagonal(int n, double kp, double kd) {
  return ComputedTorquePd(kp * Eigen::MatrixXd::Identity(n, n), kd * Eigen::MatrixXd::Identity(n, n));
}

void ComputedTorquePd::Control(const LawInput& in, int /*mode*/, Eigen::Ref<Eigen::VectorXd> u) const {
  if (kp_.rows() == 1 && in.q.size() == 1) {
    u(0) = ComputedTorque1(in, kp_(0, 0), kd_(0, 0), in.r_q(0), in.r_v(0), in.r_a(0));
    return;
  }
  ComputedTorque(in, kp_, kd_, in.r_q, in.r_v, in.r_a, true, u);
}

}  // namespace hytrack
