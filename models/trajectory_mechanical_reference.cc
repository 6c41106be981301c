#include "hytrack/models/trajectory_mechanical_reference.h"

#include <stdexcept>

namespace hytrack {

TrajectoryMechanicalReference::TrajectoryMechanicalReference(std::shared_ptr<const ReferenceTrajectory> trajectory,
                                                             std::shared_ptr<const Force> feedforward,
                                                             std::shared_ptr<const Force> force)
    : trajectory_(std::move(trajectory)), feedforward_(std::move(feedforward)), force_(std::move(force)) {
  if (!trajectory_ || !feedforward_ || !force_) {
    throw std::invalid_argument("TrajectoryMechanicalReference: a null trajectory, feedforward or force. Violated constraint: all given.");
  }
}

void TrajectoryMechanicalReference::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  const State r = trajectory_->Evaluate(t, trajectory_->IntervalAt(t));
  *q = Eigen::VectorXd::Constant(1, r(0));
  *v = Eigen::VectorXd::Constant(1, r(1));
}

void TrajectoryMechanicalReference::EvaluateOnFlight(double t, long k, int piece, Eigen::VectorXd* q,
                                                     Eigen::VectorXd* v, Eigen::VectorXd* a) const {
  const State r = trajectory_->Evaluate(t, static_cast<int>(k));
  *q = Eigen::VectorXd::Constant(1, r(0));
  *v = Eigen::VectorXd::Constant(1, r(1));
  // (1a) for the reference: r̈ = f(t, r) + u_ff(t), f on its piece just after t (a simulator
  // takes the segment's piece instead: AccelerationFromTheModel).
  if (a == nullptr) return;
  const int force_piece = force_->Piece(t, force_->NextBreakpoint(t));
  *a = Eigen::VectorXd::Constant(1, force_->Value(t, r(0), r(1), force_piece) + Feedforward(t, piece)(0));
}

Eigen::VectorXd TrajectoryMechanicalReference::Feedforward(double t, int piece) const {
  // A function of t alone, evaluated at x = 0 as the 1-DOF simulator does (ClosedLoopModel).
  return Eigen::VectorXd::Constant(1, feedforward_->Value(t, 0.0, 0.0, piece));
}

std::string TrajectoryMechanicalReference::Describe() const {
  return trajectory_->Describe() + " under " + feedforward_->Describe();
}

}  // namespace hytrack
