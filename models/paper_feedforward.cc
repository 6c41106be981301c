#include "hytrack/models/paper_feedforward.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "hytrack/models/validation.h"

namespace hytrack {

bool BouncingBallParameters::IsValid(std::string* error) const {
  const char* kStruct = "BouncingBallParameters";
  return CheckPositive(kStruct, "gravity", gravity, error) &&
         CheckInHalfOpen(kStruct, "restitution", restitution, 0.0, 1.0, error) &&
         CheckPositive(kStruct, "launch_speed", launch_speed, error);
}

double BouncingBallParameters::ApexTime() const {
  return launch_speed / (gravity * restitution * restitution);
}

double BouncingBallParameters::Period() const {
  return launch_speed / (restitution * gravity) * (1.0 + 1.0 / restitution);
}

PaperFeedforward::PaperFeedforward(const BouncingBallParameters& parameters)
    : parameters_(parameters) {
  ThrowIfInvalid(parameters_);
  period_ = parameters_.Period();
  apex_time_ = parameters_.ApexTime();
}

double PaperFeedforward::Value(double /*t*/, double /*x1*/, double /*x2*/, int piece) const {
  const double eps = parameters_.restitution;
  return piece == 0 ? (1.0 - eps * eps) * parameters_.gravity : 0.0;  // (14)
}

int PaperFeedforward::Piece(double t_begin, double t_end) const {
  // Deciding at the midpoint of the segment keeps the choice robust against a breakpoint
  // that was computed with rounding (k·T + v/(Gε²) need not be exact in floating point).
  const double mid = std::isfinite(t_end) ? 0.5 * (t_begin + t_end) : t_begin + 0.5 * apex_time_;
  double tau = std::fmod(mid, period_);
  if (tau < 0.0) tau += period_;
  return tau < apex_time_ ? 0 : 1;
}

double PaperFeedforward::NextBreakpoint(double t) const {
  // Breakpoints k·T and k·T + v/(Gε²); "strictly greater" up to rounding of t itself.
  const double slack = 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
  const double k = std::floor(t / period_);
  for (int i = -1; i <= 2; ++i) {
    const double base = (k + i) * period_;
    if (base > t + slack) return base;
    if (base + apex_time_ > t + slack) return base + apex_time_;
  }
  return (k + 3) * period_;  // not reached for finite t
}

std::string PaperFeedforward::Describe() const {
  std::ostringstream s;
  s << "feedforward (14): (1-eps^2)G = "
    << (1.0 - parameters_.restitution * parameters_.restitution) * parameters_.gravity
    << " for tau < " << apex_time_ << ", else 0; period " << period_;
  return s.str();
}

}  // namespace hytrack
