#pragma once

/// @file
/// The Lyapunov functions (11) and the function V of Theorem 2's proof.

#include <Eigen/Core>

#include "hytrack/models/force.h"

namespace hytrack {

/// |e|²_P = eᵀ P e.
double WeightedSquaredNorm(const Eigen::Vector2d& e, const Eigen::Matrix2d& P);

/// V_a(r, x) = |x − r|²_P  (11).
double LyapunovA(const State& r, const State& x, const Eigen::Matrix2d& P);
/// V_b(r, x) = |x + r/ε|²_P  (11): the reference has jumped, the plant has not.
double LyapunovB(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon);
/// V_c(r, x) = |x/ε + r|²_P  (11): the plant has jumped, the reference has not.
double LyapunovC(const State& r, const State& x, const Eigen::Matrix2d& P, double epsilon);

/// Theorem 2's V: min(V_a, V_b) when r2 ≥ 0 and min(V_a, V_c) when r2 < 0 (the form the proof
/// in [24] gives for small d_ε).
double TheoremTwoLyapunov(const State& r, const State& x, const Eigen::Matrix2d& P,
                          double epsilon);

}  // namespace hytrack
