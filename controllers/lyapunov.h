#pragma once

/// @file
/// The Lyapunov functions (11) and the function V of Theorem 2's proof.

#include <Eigen/Core>

#include "hytrack/models/force.h"

namespace hytrack {

// Defined here, inline: law (12)'s switching functions evaluate three of them at every root
// check, and out of line they were 15 % of a run under the affine flow.

/// |e|²_P = eᵀ P e.
inline double WeightedSquaredNorm(const Eigen::Vector2d& e, const Eigen::Matrix2d& P) {
  return e.dot(P * e);
}

/// V_a(r, x) = |x − r|²_P  (11).
inline double LyapunovA(const State& r, const State& x, const Eigen::Matrix2d& P) {
  return WeightedSquaredNorm(x - r, P);
}
/// V_b(r, x) = |x + r/ε|²_P  (11): the reference has jumped, the plant has not.
inline double LyapunovB(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon) {
  return WeightedSquaredNorm(x + r / epsilon, P);
}
/// V_c(r, x) = |x/ε + r|²_P  (11): the plant has jumped, the reference has not.
inline double LyapunovC(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon) {
  return WeightedSquaredNorm(x / epsilon + r, P);
}

/// Theorem 2's V: min(V_a, V_b) when r2 ≥ 0 and min(V_a, V_c) when r2 < 0 (the form the proof
/// in [24] gives for small d_ε).
double TheoremTwoLyapunov(const State& r, const State& x, const Eigen::Matrix2d& P,
                          double epsilon);

}  // namespace hytrack
