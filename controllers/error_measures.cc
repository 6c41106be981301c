#include "hytrack/controllers/error_measures.h"

#include <algorithm>
#include <cmath>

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
  // (5); the root of the smaller square is the smaller root (sqrt is monotone and correctly
  // rounded), one square root instead of two.
  return std::sqrt(std::min((mx - mr).squaredNorm(), (mx + mr).squaredNorm()));
}

}  // namespace hytrack
