#pragma once

/// @file
/// Rigorous sign decisions for a polynomial p(τ) = Σ_{m=0}^{D} p_m τ^m on an interval, used by
/// AffineFlowIntegrator to decide whether a root function crosses zero inside a step.

namespace hytrack {

/// The largest degree these functions accept.
constexpr int kMaxPolynomialDegree = 128;

/// +1 or −1 when p has that sign on all of [a, b], else 0. Decided from the Taylor coefficients
/// q_k of p at the midpoint m (p(m + σ) = Σ q_k σ^k, |σ| ≤ r = (b − a)/2):
/// sign(q_0) holds on [a, b] when |q_0| > Σ_{k≥1} |q_k| r^k + margin + the rounding bound of the
/// shift. `margin` ≥ 0 covers errors of p itself (its coefficients' own rounding, a model error).
int CertifiedSign(const double* p, int degree, double a, double b, double margin);

/// The same as CertifiedSign on [0, b] straight from p's coefficients (no shift; O(D)): a cheap
/// first test that decides most steps.
int CertifiedSignFromZero(const double* p, int degree, double b, double margin);

/// Writes the coefficients of p′ (degree − 1 of them; p′ = 0 when degree is 0).
void Derivative(const double* p, int degree, double* dp);

}  // namespace hytrack
