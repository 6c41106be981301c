#pragma once

/// @file
/// Tracking error measures: Euclidean, d_ideal of [11], and d_ε of (5) with M_ε of (4).

#include "hytrack/models/force.h"

namespace hytrack {

/// |x − r|.
double EuclideanError(const State& r, const State& x);

/// d_ideal(r, x) = min(|x − r|, |x + r|), the measure of [11] for ε = 1.
double IdealDistance(const State& r, const State& x);

/// M_ε(x) = (x1, α(x) x2) with α = 1/ε for x2 > 0 and 1 for x2 ≤ 0  (4).
State DissipativeCoordinates(const State& x, double epsilon);

/// d_ε(r, x) = min(|M_ε(x) − M_ε(r)|, |M_ε(x) + M_ε(r)|)  (5). Invariant under a jump (1b) of
/// either argument with the same ε, and continuous on (C ∪ D)².
double DissipativeDistance(const State& r, const State& x, double epsilon);

/// d_ε(r, x)² with α's 1/ε given: for a caller that evaluates d_ε row after row (one division
/// per run instead of two per row). sqrt of it is DissipativeDistance(r, x, 1 / inverse_epsilon)
/// to the bit.
double SquaredDissipativeDistance(const State& r, const State& x, double inverse_epsilon);

}  // namespace hytrack
