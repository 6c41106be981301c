#pragma once

/// @file
/// The baseline tracking law for an n-DOF MechanicalModel (issue 21, item 6): PD in
/// computed-torque form on the joint coordinates. For n = 1 with M = 1 and h = −f it is case a
/// of (12): u = −f(x) + (u_ff + f(r)) − [k_p k_d](x − r), since r̈ = u_ff + f(r).

#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// The plant's state and its model terms at (t, x), computed once per evaluation by the
/// simulator and shared with the law (computed-torque laws need M and h, as the flow does).
struct PlantTerms {
  Eigen::VectorXd q, v;  ///< x = (q, v)
  Eigen::MatrixXd M;     ///< M(q)
  Eigen::VectorXd h;     ///< h(t, q, v)
};

/// A tracking law u(t, r, x) for an n-DOF model; stateless and thread-safe.
class MechanicalTrackingLaw {
 public:
  virtual ~MechanicalTrackingLaw() = default;
  virtual std::string Name() const = 0;
  /// u (num_inputs) at time t for the reference (r_q, r_v) with acceleration r_a and the
  /// plant x with its terms.
  virtual Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                  const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                  const PlantTerms& x) const = 0;
  /// True when u is affine in (r_q, r_v, r_a, x_q, x_v) and does not depend on t whenever the
  /// model is affine (MechanicalModel::IsAffine: constant M, h affine): then the closed loop is
  /// affine and SimulatorOptions::method = affine applies.
  virtual bool IsAffine() const { return false; }
};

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
