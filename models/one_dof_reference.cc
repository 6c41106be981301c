#include "hytrack/models/one_dof_reference.h"

#include <limits>
#include <stdexcept>
#include <utility>

namespace hytrack {

OneDofReference::OneDofReference(std::shared_ptr<const ReferenceTrajectory> closed_form,
                                 std::shared_ptr<const Force> feedforward, std::shared_ptr<const Force> force)
    : closed_form_(std::move(closed_form)), feedforward_(std::move(feedforward)), force_(std::move(force)) {
  if (!force_) throw std::invalid_argument("OneDofReference::force = null. Violated constraint: the plant's force.");
}

void OneDofReference::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  const State r = closed_form_->Evaluate(t, closed_form_->IntervalAt(t));
  q->setConstant(1, r(0));
  v->setConstant(1, r(1));
}

void OneDofReference::EvaluateOnFlight(double t, long k, int piece, Eigen::VectorXd* q, Eigen::VectorXd* v,
                                       Eigen::VectorXd* a) const {
  const State r = closed_form_->Evaluate(t, static_cast<int>(k));
  q->setConstant(1, r(0));
  v->setConstant(1, r(1));
  // (1a) for the reference: r̈ = f(t, r) + u_ff(t), f on its piece just after t (a simulator
  // takes the segment's piece instead: AccelerationFromTheModel).
  if (a == nullptr) return;
  const int force_piece = force_->Piece(t, force_->NextBreakpoint(t));
  a->setConstant(1, force_->Value(t, r(0), r(1), force_piece) + FeedforwardValue(t, piece));
}

void OneDofReference::CalcFeedforward(double t, int piece, Eigen::VectorXd* u) const {
  // A function of t alone, evaluated at x = 0.
  u->setConstant(1, FeedforwardValue(t, piece));
}

double OneDofReference::NextBreakpoint(double t) const {
  return feedforward_ ? feedforward_->NextBreakpoint(t) : std::numeric_limits<double>::infinity();
}

std::string OneDofReference::Describe() const {
  const std::string ff = feedforward_ ? feedforward_->Describe() : "u_ff = 0";
  return (closed_form_ ? closed_form_->Describe() : "integrated from r(t0)") + " under " + ff;
}

}  // namespace hytrack
