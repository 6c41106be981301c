#pragma once

/// @file
/// The baseline tracking law for an n-DOF MechanicalModel (issue 21, item 6): PD in
/// computed-torque form on the joint coordinates. For n = 1 with M = 1 and h = −f it is case a
/// of (12): u = −f(x) + (u_ff + f(r)) − [k_p k_d](x − r), since r̈ = u_ff + f(r).

#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/mechanical_tracking_law.h"
#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// u = M(x)(r̈ − K_p e − K_d ė) + h(t, x), e = x_q − r_q: between impacts the error obeys
/// ë + K_d ė + K_p e = 0 exactly (a fully actuated model, B = I).
class ComputedTorquePd final : public MechanicalTrackingLaw {
 public:
  /// @throws std::invalid_argument when K_p or K_d is not square, of different sizes, or not
  ///         finite (the message names it).
  ComputedTorquePd(Eigen::MatrixXd kp, Eigen::MatrixXd kd);
  /// Diagonal gains k_p I, k_d I for n DOF.
  static ComputedTorquePd Diagonal(int n, double kp, double kd);

  std::string Name() const override { return "pd"; }
  bool IsAffine() const override { return true; }
  Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                          const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a, const PlantTerms& x) const override;
  const Eigen::MatrixXd& kp() const { return kp_; }
  const Eigen::MatrixXd& kd() const { return kd_; }

 private:
  Eigen::MatrixXd kp_, kd_;
};

}  // namespace hytrack
