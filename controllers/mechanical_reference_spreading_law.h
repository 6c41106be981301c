#pragma once

/// @file
/// Reference spreading and the hybrid PD for n-DOF models (issue 23), the n-DOF form of
/// ReferenceSpreadingLaw.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/mechanical_tracking_law.h"
#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/models/periodic_impacting_reference.h"

namespace hytrack {

/// u = M(x)(ρ̈ − K_p (x_q − ρ_q) − K_d (x_v − ρ_v)) + h(t, x) on the reference ρ of the plant's
/// detected contact state, with the modes and the window rule of ReferenceSpreadingLaw
/// (SpreadingSchedule). The extended references are the generator's flights continued: flight
/// k − 1 past its impact t_k (ante), flight k + 1 before its start t_k (post), both the quintics
/// of PeriodicImpactingReference evaluated outside their interval, so the analytic and the
/// integrated extension coincide up to the integration error (u_ff is the inverse dynamics of
/// the same quintic). Δ = options.extension.window, or window_fraction × the period.
/// In the interim modes K_d is dropped. Not affine (refused by method affine).
class MechanicalReferenceSpreadingLaw final : public MechanicalTrackingLaw {
 public:
  /// @throws std::invalid_argument when the gains are not square n × n and finite, the
  ///         reference is null or the options are not valid.
  MechanicalReferenceSpreadingLaw(Eigen::MatrixXd kp, Eigen::MatrixXd kd,
                                  std::shared_ptr<const PeriodicImpactingReference> reference,
                                  const ReferenceSpreadingOptions& options, std::string name);

  std::string Name() const override { return name_; }
  bool UsesImpactHistory() const override { return true; }
  int HistoryMode(double t, const MechanicalImpactHistory& history) const override;
  double NextHistoryTime(double t, const MechanicalImpactHistory& history) const override;
  Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                          const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                          const PlantTerms& x) const override;
  Eigen::VectorXd ControlInMode(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                const PlantTerms& x, int mode) const override;

  double window() const { return window_; }
  const ReferenceSpreadingOptions& options() const { return options_; }

 private:
  SpreadingSchedule Schedule() const;

  Eigen::MatrixXd kp_, kd_;
  std::shared_ptr<const PeriodicImpactingReference> reference_;
  ReferenceSpreadingOptions options_;
  std::string name_;
  double window_;
};

}  // namespace hytrack
