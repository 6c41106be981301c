#include "hytrack/controllers/error_measures.h"

#include <algorithm>

namespace hytrack {

double EuclideanError(const State& r, const State& x) { return (x - r).norm(); }

double IdealDistance(const State& r, const State& x) {
  return std::min((x - r).norm(), (x + r).norm());
}

State DissipativeCoordinates(const State& x, double epsilon) {
  const double alpha = x(1) > 0.0 ? 1.0 / epsilon : 1.0;  // (4)
  return State(x(0), alpha * x(1));
}

double DissipativeDistance(const State& r, const State& x, double epsilon) {
  const State mx = DissipativeCoordinates(x, epsilon);
  const State mr = DissipativeCoordinates(r, epsilon);
  return std::min((mx - mr).norm(), (mx + mr).norm());  // (5)
}

}  // namespace hytrack
