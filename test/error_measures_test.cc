// d_ε (5) and M_ε (4): invariance under jumps (1b) and continuity, on many random states.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "hytrack/controllers/error_measures.h"

namespace hytrack {
namespace {

State RandomState(std::mt19937& rng, bool on_constraint_falling) {
  std::uniform_real_distribution<double> pos(0.0, 5.0), vel(-10.0, 10.0);
  if (on_constraint_falling) return State(0.0, -std::abs(vel(rng)) - 1e-3);  // x ∈ D
  return State(pos(rng), vel(rng));
}

State Jump(const State& x, double eps) { return State(x(0), -eps * x(1)); }

TEST(DissipativeDistance, InvariantUnderAJumpOfEitherCopy) {
  std::mt19937 rng(42);
  for (double eps : {0.2, 0.5, 0.9, 1.0}) {
    for (int k = 0; k < 2000; ++k) {
      const State r = RandomState(rng, false);
      const State x_d = RandomState(rng, true);
      EXPECT_NEAR(DissipativeDistance(r, Jump(x_d, eps), eps), DissipativeDistance(r, x_d, eps),
                  1e-12)
          << "x jumps, eps = " << eps;
      const State r_d = RandomState(rng, true);
      const State x = RandomState(rng, false);
      EXPECT_NEAR(DissipativeDistance(Jump(r_d, eps), x, eps), DissipativeDistance(r_d, x, eps),
                  1e-12)
          << "r jumps, eps = " << eps;
    }
  }
}

// M_ε is Lipschitz with constant 1/ε (α jumps where x2 = 0, but multiplies x2 there), so d_ε is
// Lipschitz with constant 1/ε in each argument.
TEST(DissipativeDistance, ContinuousWithLipschitzConstantOneOverEps) {
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0.0, 1e-6);
  const double eps = 0.5;
  for (int k = 0; k < 5000; ++k) {
    State r = RandomState(rng, false), x = RandomState(rng, false);
    if (k % 3 == 0) r(1) = 0.0;  // straddle α's switch
    if (k % 5 == 0) x(1) = 0.0;
    const State dr(step(rng), step(rng)), dx(step(rng), step(rng));
    const double change = std::abs(DissipativeDistance(r + dr, x + dx, eps) -
                                   DissipativeDistance(r, x, eps));
    EXPECT_LE(change, (dr.norm() + dx.norm()) / eps * (1.0 + 1e-9) + 1e-15);
  }
}

TEST(DissipativeDistance, ReducesToIdealDistanceForEpsOne) {
  std::mt19937 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const State r = RandomState(rng, false), x = RandomState(rng, false);
    EXPECT_DOUBLE_EQ(DissipativeDistance(r, x, 1.0), IdealDistance(r, x));
  }
}

TEST(DissipativeCoordinates, ScalesOnlyRisingVelocities) {
  EXPECT_EQ(DissipativeCoordinates(State(1.0, 2.0), 0.5), State(1.0, 4.0));
  EXPECT_EQ(DissipativeCoordinates(State(1.0, -2.0), 0.5), State(1.0, -2.0));
  EXPECT_EQ(DissipativeCoordinates(State(1.0, 0.0), 0.5), State(1.0, 0.0));
  EXPECT_DOUBLE_EQ(EuclideanError(State(0, 0), State(3, 4)), 5.0);
}

}  // namespace
}  // namespace hytrack
