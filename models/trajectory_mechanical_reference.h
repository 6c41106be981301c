#pragma once

/// @file
/// A 1-DOF closed-form reference (ReferenceTrajectory, with its feedforward) as the n = 1 case
/// of MechanicalReference (issue 21): the paper's (14)–(15) for MechanicalSimulator.

#include <memory>
#include <string>

#include "hytrack/models/force.h"
#include "hytrack/models/mechanical_reference.h"
#include "hytrack/models/reference_trajectory.h"

namespace hytrack {

/// Flight k is the trajectory's flow interval k; q̈ = u_ff + f on it (the reference is the
/// plant (1) under u_ff) and u_ff is the feedforward's value, with the feedforward's pieces and
/// breakpoints (a piece of (14): before or after the apex). A force f with breakpoints is
/// evaluated on the simulator's segment piece (AccelerationFromTheModel, PlantMechanicalModel).
class TrajectoryMechanicalReference final : public MechanicalReference {
 public:
  /// @throws std::invalid_argument when an argument is null.
  TrajectoryMechanicalReference(std::shared_ptr<const ReferenceTrajectory> trajectory,
                                std::shared_ptr<const Force> feedforward, std::shared_ptr<const Force> force);

  int num_dofs() const override { return 1; }
  double ImpactTime(long k) const override { return trajectory_->ImpactTime(static_cast<int>(k)); }
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const override;
  void EvaluateOnFlight(double t, long k, int piece, Eigen::VectorXd* q, Eigen::VectorXd* v,
                        Eigen::VectorXd* a) const override;
  Eigen::VectorXd Feedforward(double t, int piece) const override;
  /// r̈ = f(t, r) + u_ff on the force's piece of the segment: the simulator's, from the model.
  bool AccelerationFromTheModel() const override { return true; }
  /// The feedforward's own declaration (Force::IsAffine: constant on its pieces, as (14)).
  bool FeedforwardConstantOnPieces() const override { return feedforward_->IsAffine(); }
  int Piece(double t_begin, double t_end) const override { return feedforward_->Piece(t_begin, t_end); }
  double NextBreakpoint(double t) const override { return feedforward_->NextBreakpoint(t); }
  std::string Describe() const override;

 private:
  std::shared_ptr<const ReferenceTrajectory> trajectory_;
  std::shared_ptr<const Force> feedforward_;
  std::shared_ptr<const Force> force_;
};

}  // namespace hytrack
