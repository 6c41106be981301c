#include "hytrack/controllers/computed_torque_pd.h"

#include <stdexcept>
#include <utility>

namespace hytrack {

ComputedTorquePd::ComputedTorquePd(Eigen::MatrixXd kp, Eigen::MatrixXd kd) : kp_(std::move(kp)), kd_(std::move(kd)) {
  auto size = [](const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); };
  if (kp_.rows() == 0 || kp_.rows() != kp_.cols() || kd_.rows() != kd_.cols() || kp_.rows() != kd_.rows()) {
    throw std::invalid_argument("ComputedTorquePd: K_p = " + size(kp_) + ", K_d = " + size(kd_) +
                                ". Violated constraint: both n x n with the same n.");
  }
  if (!kp_.allFinite() || !kd_.allFinite()) {
    throw std::invalid_argument("ComputedTorquePd: K_p, K_d. Violated constraint: finite.");
  }
}

ComputedTorquePd ComputedTorquePd::Diagonal(int n, double kp, double kd) {
  return ComputedTorquePd(kp * Eigen::MatrixXd::Identity(n, n), kd * Eigen::MatrixXd::Identity(n, n));
}

Eigen::VectorXd ComputedTorquePd::Control(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& r_q,
                                          const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                          const PlantTerms& x) const {
  if (x.q.size() != kp_.rows()) {
    throw std::invalid_argument("ComputedTorquePd: gains for n = " + std::to_string(kp_.rows()) +
                                ", a model with n = " + std::to_string(x.q.size()));
  }
  return x.M * (r_a - kp_ * (x.q - r_q) - kd_ * (x.v - r_v)) + x.h;
}

}  // namespace hytrack
