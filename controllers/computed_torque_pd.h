#pragma once

/// @file
/// The baseline tracking law "pd": PD in computed-torque form on the joint coordinates. For
/// n = 1 with M = 1 and h = −f it is case a of (12), u = −f(x) + (u_ff + f(r)) − [k_p k_d](x − r),
/// since r̈ = u_ff + f(r): the Euclidean PD of the paper's comparison.

#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_law.h"

namespace hytrack {

/// u = M(x)(r̈ − K_p e − K_d ė) + h(t, x), e = x_q − r_q: between impacts the error obeys
/// ë + K_d ė + K_p e = 0 exactly (a fully actuated model, B = I). It ignores the impacts.
class ComputedTorquePd final : public TrackingLaw {
 public:
  /// @throws std::invalid_argument when K_p or K_d is not square, of different sizes, or not
  ///         finite (the message names it).
  ComputedTorquePd(Eigen::MatrixXd kp, Eigen::MatrixXd kd, double restitution = 0.5);
  /// The gains' K_p and K_d.
  explicit ComputedTorquePd(const ControllerGains& gains);
  /// Diagonal gains k_p I, k_d I for n DOF.
  static ComputedTorquePd Diagonal(int n, double kp, double kd);

  std::string Name() const override { return "pd"; }
  double Restitution() const override { return restitution_; }
  bool IsAffine() const override { return true; }
  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override;
  const Eigen::MatrixXd& kp() const { return kp_; }
  const Eigen::MatrixXd& kd() const { return kd_; }

 private:
  Eigen::MatrixXd kp_, kd_;
  double restitution_;
};

/// u = M(x)(a − K_p (x_q − q) − K_d (x_v − v)) + h(t, x) toward the target (q, v, a), the form of
/// every computed-torque law here (without K_d: `velocity_feedback` false). @throws
/// std::invalid_argument when the gains are not n × n for the input's n.
void ComputedTorque(const LawInput& in, const Eigen::MatrixXd& kp, const Eigen::MatrixXd& kd,
                    const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& a,
                    bool velocity_feedback, Eigen::Ref<Eigen::VectorXd> u);

/// The same for n = 1 with scalar gains and target: the paper's plant (1), evaluated at every
/// right-hand side without vector temporaries.
inline double ComputedTorque1(const LawInput& in, double kp, double kd, double q, double v, double a) {
  return in.M(0, 0) * (a - kp * (in.q(0) - q) - kd * (in.v(0) - v)) + in.h(0);
}

}  // namespace hytrack
