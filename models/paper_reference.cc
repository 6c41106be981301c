#include "hytrack/models/paper_reference.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "hytrack/models/validation.h"

namespace hytrack {

PaperReference::PaperReference(const BouncingBallParameters& parameters)
    : parameters_(parameters) {
  ThrowIfInvalid(parameters_);
  period_ = parameters_.Period();
  apex_time_ = parameters_.ApexTime();
}

State PaperReference::Evaluate(double t, int j) const {
  const double G = parameters_.gravity;
  const double eps2 = parameters_.restitution * parameters_.restitution;
  const double v = parameters_.launch_speed;
  // τ measured from the start of flow interval j rather than t mod T, so that the interval's
  // formula extends smoothly past its impact (the simulator may evaluate there).
  const double tau = t - j * period_;
  if (tau < apex_time_) {  // (15), first case
    return State(v * tau - 0.5 * G * eps2 * tau * tau, v - G * eps2 * tau);
  }
  const double s = tau - apex_time_;  // (15), second case
  return State(v * v / (2.0 * G * eps2) - 0.5 * G * s * s, -G * s);
}

int PaperReference::IntervalAt(double t) const {
  const double slack = 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
  return static_cast<int>(std::floor((t + slack) / period_));
}

std::string PaperReference::Describe() const {
  std::ostringstream s;
  s << "analytic reference (15): v = " << parameters_.launch_speed << ", period " << period_
    << ", apex " << parameters_.launch_speed * parameters_.launch_speed /
                        (2.0 * parameters_.gravity * parameters_.restitution *
                         parameters_.restitution)
    << " at tau = " << apex_time_;
  return s.str();
}

}  // namespace hytrack
