#include "hytrack/solver/polynomial_sign.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hytrack {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

int Decide(double q0, double spread, double magnitude, int degree, double margin) {
  // Rounding of the sums and of the shift: a few ulp per term, bounded by degree·ε·Σ|terms|.
  const double rounding = 4.0 * (degree + 2) * kEps * magnitude;
  if (std::abs(q0) > spread + margin + rounding) return q0 > 0.0 ? 1 : -1;
  return 0;
}

}  // namespace

int CertifiedSignFromZero(const double* p, int degree, double b, double margin) {
  double spread = 0.0, power = 1.0;
  for (int k = 1; k <= degree; ++k) {
    power *= b;
    spread += std::abs(p[k]) * power;
  }
  return Decide(p[0], spread, std::abs(p[0]) + spread, degree, margin);
}

int CertifiedSign(const double* p, int degree, double a, double b, double margin) {
  // Taylor shift to the midpoint by repeated synthetic division (Horner): O(D²).
  const double m = 0.5 * (a + b), r = 0.5 * (b - a);
  double q[kMaxPolynomialDegree + 1];
  std::copy(p, p + degree + 1, q);
  // Σ |p_k| (2|m| + r)^k bounds every intermediate sum of the shift.
  double magnitude = 0.0, reach = 1.0;
  for (int k = 0; k <= degree; ++k, reach *= 2.0 * std::abs(m) + r) magnitude += std::abs(p[k]) * reach;
  for (int i = 0; i < degree; ++i) {
    for (int k = degree - 1; k >= i; --k) q[k] += m * q[k + 1];
  }
  double spread = 0.0, power = 1.0;
  for (int k = 1; k <= degree; ++k) {
    power *= r;
    spread += std::abs(q[k]) * power;
  }
  return Decide(q[0], spread, magnitude, degree, margin);
}

void Derivative(const double* p, int degree, double* dp) {
  if (degree == 0) {
    dp[0] = 0.0;
    return;
  }
  for (int k = 1; k <= degree; ++k) dp[k - 1] = k * p[k];
}

}  // namespace hytrack
