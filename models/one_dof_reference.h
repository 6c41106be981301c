#pragma once

/// @file
/// The reference of the 1-DOF plant (1): the paper's (14)–(15), or any closed form with its
/// feedforward, as a Reference.

#include <memory>
#include <string>

#include "hytrack/models/force.h"
#include "hytrack/models/reference.h"
#include "hytrack/models/reference_trajectory.h"

namespace hytrack {

/// Flight k is the trajectory's flow interval k; q̈ = f + u_ff on it (the reference is the
/// plant (1) under u_ff), u_ff the feedforward's value with the feedforward's pieces and
/// breakpoints (a piece of (14): before or after the apex). A force f with breakpoints is
/// evaluated on the simulator's segment piece (AccelerationFromTheModel). Without a closed
/// form the reference is its feedforward alone, for the integrated copy of (6) from the
/// problem's r(t0).
class OneDofReference final : public Reference {
 public:
  /// `closed_form` may be null (HasClosedForm() false) and `feedforward` null (u_ff = 0).
  /// @throws std::invalid_argument when `force` is null.
  OneDofReference(std::shared_ptr<const ReferenceTrajectory> closed_form, std::shared_ptr<const Force> feedforward,
                  std::shared_ptr<const Force> force);

  int num_dofs() const override { return 1; }
  bool HasClosedForm() const override { return closed_form_ != nullptr; }
  double ImpactTime(long k) const override { return closed_form_->ImpactTime(static_cast<int>(k)); }
  long FlightAt(double t) const override { return closed_form_->IntervalAt(t); }
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const override;
  void EvaluateOnFlight(double t, long k, int piece, Eigen::VectorXd* q, Eigen::VectorXd* v,
                        Eigen::VectorXd* a) const override;
  void CalcFeedforward(double t, int piece, Eigen::VectorXd* u) const override;
  /// u_ff on piece `piece` at t (0 without a feedforward).
  double FeedforwardValue(double t, int piece) const {
    return feedforward_ ? feedforward_->Value(t, 0.0, 0.0, piece) : 0.0;
  }
  /// r̈ = f(t, r) + u_ff on the force's piece of the segment: the simulator's, from the model.
  bool AccelerationFromTheModel() const override { return true; }
  /// The feedforward's own declaration (Force::IsAffine: constant on its pieces, as (14)).
  bool FeedforwardConstantOnPieces() const override { return !feedforward_ || feedforward_->IsAffine(); }
  int Piece(double t_begin, double t_end) const override {
    return feedforward_ ? feedforward_->Piece(t_begin, t_end) : 0;
  }
  double NextBreakpoint(double t) const override;
  std::string Describe() const override;

  /// The closed form, or null.
  const ReferenceTrajectory* closed_form() const { return closed_form_.get(); }
  const std::shared_ptr<const ReferenceTrajectory>& closed_form_ptr() const { return closed_form_; }
  /// The feedforward, or null (u_ff = 0).
  const std::shared_ptr<const Force>& feedforward() const { return feedforward_; }

 private:
  std::shared_ptr<const ReferenceTrajectory> closed_form_;
  std::shared_ptr<const Force> feedforward_;
  std::shared_ptr<const Force> force_;
};

}  // namespace hytrack
