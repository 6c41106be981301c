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
  // The root of the smaller square is the smaller root (sqrt is monotone and correctly
  // rounded): one square root instead of two.
  return std::sqrt(SquaredDissipativeDistance(r, x, 1.0 / epsilon));
}

double SquaredDissipativeDistance(const State& r, const State& x, double inverse_epsilon) {
  // (4) and (5), with α = 1/ε as DissipativeCoordinates computes it.
  const State mx(x(0), (x(1) > 0.0 ? inverse_epsilon : 1.0) * x(1));
  const State mr(r(0), (r(1) > 0.0 ? inverse_epsilon : 1.0) * r(1));
  return std::min((mx - mr).squaredNorm(), (mx + mr).squaredNorm());
}

}  // namespace hytrack
