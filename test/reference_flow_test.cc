// ReferenceFlow, the reference copy's exact flow on a sliding segment of method affine, against
// closed forms: free flight under gravity and the feedforward (a polynomial: the series ends),
// and a spring (the series summed over many substeps), and its refusal of a field that is not
// affine.

#include <cmath>

#include <gtest/gtest.h>

#include "hytrack/solver/reference_flow.h"

#include <Eigen/Core>

namespace hytrack {
namespace {

using V = Eigen::VectorXd;
V S(double a, double b) { return (V(2) << a, b).finished(); }

TEST(ReferenceFlow, FreeFlightIsTheParabola) {
  // ṙ = (r2, −G + u_ff) with G = 10, u_ff = 7.5: r1 = 5 t − 1.25 t², r2 = 5 − 2.5 t from (0, 5).
  ReferenceFlow flow;
  ASSERT_TRUE(flow.Start(1.0, S(0.0, 5.0), [](const V& r) { return S(r(1), -2.5); }));
  for (const double tau : {0.0, 1e-12, 0.3, 1.0, 2.0, 2.75}) {
    const V r = flow.At(1.0 + tau);
    EXPECT_NEAR(r(0), 5.0 * tau - 1.25 * tau * tau, 4e-15) << tau;
    EXPECT_NEAR(r(1), 5.0 - 2.5 * tau, 4e-15) << tau;
  }
  // Asked out of order, as CVODE does: the same values.
  EXPECT_NEAR(flow.At(1.3)(0), 1.5 - 0.1125, 4e-15);
}

TEST(ReferenceFlow, ASpringOverManySubstepsIsTheCosine) {
  // r̈ = −ω² r with ω = 3: r1 = cos 3t, r2 = −3 sin 3t; ‖A‖∞ = 9 gives substeps of 1/18 s.
  ReferenceFlow flow;
  ASSERT_TRUE(flow.Start(0.0, S(1.0, 0.0), [](const V& r) { return S(r(1), -9.0 * r(0)); }));
  for (const double t : {0.01, 0.5, 2.0, 7.3, 0.2}) {
    const V r = flow.At(t);
    EXPECT_NEAR(r(0), std::cos(3.0 * t), 1e-13) << t;
    EXPECT_NEAR(r(1), -3.0 * std::sin(3.0 * t), 4e-13) << t;
  }
}

TEST(ReferenceFlow, RefusesAFieldThatIsNotAffine) {
  ReferenceFlow flow;
  EXPECT_FALSE(flow.Start(0.0, S(1.0, 0.0), [](const V& r) { return S(r(1), -r(0) * r(0) * r(0)); }));
  EXPECT_FALSE(flow.Start(0.0, S(1.0, 0.0), [](const V& r) { return S(r(1), std::nan("")); }));
}

}  // namespace
}  // namespace hytrack
