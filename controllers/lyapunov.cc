#include "hytrack/controllers/lyapunov.h"

#include <algorithm>

namespace hytrack {

double TheoremTwoLyapunov(const State& r, const State& x, const Eigen::Matrix2d& P,
                          double epsilon) {
  const double va = LyapunovA(r, x, P);
  if (r(1) >= 0.0) return std::min(va, LyapunovB(r, x, P, epsilon));
  return std::min(va, LyapunovC(r, x, P, epsilon));
}

}  // namespace hytrack
