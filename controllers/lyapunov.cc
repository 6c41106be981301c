#include "hytrack/controllers/lyapunov.h"

#include <algorithm>

namespace hytrack {

double WeightedSquaredNorm(const Eigen::Vector2d& e, const Eigen::Matrix2d& P) {
  return e.dot(P * e);
}

double LyapunovA(const State& r, const State& x, const Eigen::Matrix2d& P) {
  return WeightedSquaredNorm(x - r, P);
}

double LyapunovB(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon) {
  return WeightedSquaredNorm(x + r / epsilon, P);
}

double LyapunovC(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon) {
  return WeightedSquaredNorm(x / epsilon + r, P);
}

double TheoremTwoLyapunov(const State& r, const State& x, const Eigen::Matrix2d& P,
                          double epsilon) {
  const double va = LyapunovA(r, x, P);
  if (r(1) >= 0.0) return std::min(va, LyapunovB(r, x, P, epsilon));
  return std::min(va, LyapunovC(r, x, P, epsilon));
}

}  // namespace hytrack
