// The impact LCP of several constraints against closed forms (one constraint: Newton's law; a
// corner; a stack of two balls; a rod landing level; redundant constraints) and against its own
// definition on random impacts (complementarity, the energy balance).

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "hytrack/models/lcp.h"
#include "hytrack/models/multi_contact_impact.h"

namespace hytrack {
namespace {

double KineticEnergy(const Eigen::MatrixXd& M, const Eigen::VectorXd& v) { return 0.5 * v.dot(M * v); }

TEST(MultiContactImpact, OneConstraintIsNewtonsLaw) {
  Eigen::MatrixXd A(3, 3);
  A << 2.0, 0.3, -0.1, 0.3, 1.5, 0.2, -0.1, 0.2, 0.8;
  const Eigen::MatrixXd M = A * A.transpose() + Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd W(1, 3);
  W << 0.4, -1.0, 0.7;
  const Eigen::Vector3d v(0.5, 2.0, -0.3);  // γ⁻ = W v = −2.41
  const double e = 0.6;
  const MultiContactImpactOutcome out =
      ApplyMultiContactImpact(M, W, Eigen::VectorXd::Zero(1), v, Eigen::VectorXd::Constant(1, e));
  ASSERT_TRUE(out.solved) << out.message;
  const Eigen::VectorXd minv_wt = M.llt().solve(W.transpose());
  const double gamma = (W * v)(0), wmw = (W * minv_wt)(0);
  const Eigen::VectorXd expected = v - (1.0 + e) * gamma / wmw * minv_wt;  // ApplyImpactLaw's closed form
  EXPECT_LT((out.v_post - expected).norm(), 1e-13);
  EXPECT_NEAR(out.impulse(0), -(1.0 + e) * gamma / wmw, 1e-13);
  EXPECT_NEAR(out.normal_velocity_post(0), -e * gamma, 1e-13);
  EXPECT_NEAR(out.energy_loss, KineticEnergy(M, v) - KineticEnergy(M, out.v_post), 1e-12);
  EXPECT_EQ(out.rank, 1);
}

// A point mass of 2 kg into the corner of the walls x = 0 and y = 0: each wall reverses its own
// component, Λ_i = m (1 + ε_i) |γ_i⁻|.
TEST(MultiContactImpact, CornerReflectsEachComponentByItsOwnRestitution) {
  const Eigen::MatrixXd M = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd W = Eigen::MatrixXd::Identity(2, 2);
  const MultiContactImpactOutcome out =
      ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), Eigen::Vector2d(-1.0, -3.0), Eigen::Vector2d(0.5, 0.8));
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_EQ(out.involved, (std::vector<int>{0, 1}));
  EXPECT_NEAR(out.v_post(0), 0.5, 1e-14);
  EXPECT_NEAR(out.v_post(1), 2.4, 1e-14);
  EXPECT_NEAR(out.impulse(0), 3.0, 1e-14);
  EXPECT_NEAR(out.impulse(1), 10.8, 1e-13);
}

// Two balls stacked on a floor (q = heights of the lower, 3 kg, and upper, 1 kg; g1 = q1 the
// floor, g2 = q2 − q1 the contact between them) falling together at 2 m/s: the simultaneous
// impact sends both up at ε V = 1.4 m/s, one body; Λ1 = (m1 + m2)(1 + ε) V, Λ2 = m2 (1 + ε) V.
TEST(MultiContactImpact, StackOfTwoBallsBouncesAsOneBody) {
  const Eigen::MatrixXd M = Eigen::Vector2d(3.0, 1.0).asDiagonal();
  Eigen::MatrixXd W(2, 2);
  W << 1.0, 0.0, -1.0, 1.0;
  const Eigen::Vector2d v(-2.0, -2.0);
  const MultiContactImpactOutcome out =
      ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), v, Eigen::Vector2d(0.7, 0.7));
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_EQ(out.involved, (std::vector<int>{0, 1}));  // the contact between them is at rest (γ2⁻ = 0)
  EXPECT_NEAR(out.v_post(0), 1.4, 1e-13);
  EXPECT_NEAR(out.v_post(1), 1.4, 1e-13);
  EXPECT_NEAR(out.impulse(0), 13.6, 1e-12);
  EXPECT_NEAR(out.impulse(1), 3.4, 1e-12);
  EXPECT_NEAR(out.energy_loss, (1.0 - 0.49) * 0.5 * 4.0 * 4.0, 1e-12);
}

// A rod (q = x, y, θ; m = 2 kg, J = 0.5 kg m², L = 1.2 m) landing level on both ends at once,
// g1,2 = y ∓ (L/2) sin θ: by symmetry it leaves at ε V without spin, each end taking half the
// impulse m (1 + ε) V.
TEST(MultiContactImpact, LevelRodLandsOnBothEndsAndLeavesWithoutSpin) {
  const double m = 2.0, J = 0.5, L = 1.2, V = 3.0, e = 0.5;
  const Eigen::MatrixXd M = Eigen::Vector3d(m, m, J).asDiagonal();
  Eigen::MatrixXd W(2, 3);
  W << 0.0, 1.0, -L / 2, 0.0, 1.0, L / 2;
  const MultiContactImpactOutcome out =
      ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), Eigen::Vector3d(0.0, -V, 0.0), Eigen::Vector2d(e, e));
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_NEAR(out.v_post(1), e * V, 1e-13);
  EXPECT_NEAR(out.v_post(2), 0.0, 1e-13);
  EXPECT_NEAR(out.impulse(0), m * (1.0 + e) * V / 2, 1e-12);
  EXPECT_NEAR(out.impulse(1), m * (1.0 + e) * V / 2, 1e-12);
}

// A spinning rod whose ends both close, the second fast: with J > m (L/2)² an impulse at one end
// lifts the other (D12 = 1/m − (L/2)²/J > 0), so the first end takes none and leaves faster than
// Newton's law alone would send it (γ1⁺ > −ε γ1⁻). (With J < m (L/2)² it would press the first
// end down, and both push.)
TEST(MultiContactImpact, ASpinningRodPushesOnOneEndAndLiftsTheOther) {
  const double m = 2.0, J = 1.0, L = 1.2, e = 0.5;
  const Eigen::MatrixXd M = Eigen::Vector3d(m, m, J).asDiagonal();
  Eigen::MatrixXd W(2, 3);
  W << 0.0, 1.0, -L / 2, 0.0, 1.0, L / 2;
  const Eigen::Vector3d v(0.0, -1.0, -1.5);  // end velocities γ⁻ = (−0.1, −1.9)
  const MultiContactImpactOutcome out =
      ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), v, Eigen::Vector2d(e, e));
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_EQ(out.impulse(0), 0.0);
  EXPECT_NEAR(out.impulse(1), (1.0 + e) * 1.9 / (1.0 / m + L * L / (4 * J)), 1e-12);  // end 2 alone
  EXPECT_NEAR(out.normal_velocity_post(1), -e * out.normal_velocity_pre(1), 1e-13);
  EXPECT_GT(out.normal_velocity_post(0), -e * out.normal_velocity_pre(0));
  EXPECT_GE(out.energy_loss, 0.0);
}

// Two copies of one constraint (g1 = g2 = x): D is singular, the impulses are not unique, but
// v⁺ and their sum are.
TEST(MultiContactImpact, RedundantConstraintsGiveTheUniqueVelocity) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const Eigen::MatrixXd W = Eigen::MatrixXd::Ones(2, 1);
  const MultiContactImpactOutcome out = ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(),
                                                                Eigen::VectorXd::Constant(1, -3.0), Eigen::Vector2d(0.5, 0.5));
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_EQ(out.rank, 1);
  EXPECT_NEAR(out.v_post(0), 1.5, 1e-13);
  EXPECT_NEAR(out.impulse.sum(), 9.0, 1e-12);
  EXPECT_GE(out.impulse.minCoeff(), 0.0);
}

TEST(MultiContactImpact, OpenOrSeparatingConstraintsTakeNoPart) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd W = Eigen::MatrixXd::Identity(2, 2);
  // Constraint 0 is open (g = 0.1); constraint 1 is closed but separating (γ = +1).
  const MultiContactImpactOutcome out = ApplyMultiContactImpact(M, W, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(-1.0, 1.0),
                                                                Eigen::Vector2d(0.5, 0.5));
  ASSERT_TRUE(out.solved);
  EXPECT_TRUE(out.involved.empty());
  EXPECT_EQ(out.v_post, Eigen::Vector2d(-1.0, 1.0));
  EXPECT_EQ(out.energy_loss, 0.0);
}

// On random impacts of up to 4 constraints in up to 4 DOF: the solution satisfies the LCP's
// definition, constraints with an impulse leave at exactly −ε γ⁻, and the kinetic energy lost is
// −½ Λᵀ(γ⁺ + γ⁻) ≥ 0.
TEST(MultiContactImpact, RandomImpactsSatisfyTheLcpAndLoseEnergy) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 4, m = 1 + (trial / 4) % 4;
    Eigen::MatrixXd A(n, n), W(m, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = u(rng);
    }
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) W(i, j) = u(rng);
    }
    const Eigen::MatrixXd M = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd v(n), e(m);
    for (int j = 0; j < n; ++j) v(j) = 3.0 * u(rng);
    for (int i = 0; i < m; ++i) e(i) = unit(rng);
    const MultiContactImpactOutcome out = ApplyMultiContactImpact(M, W, Eigen::VectorXd::Zero(m), v, e);
    ASSERT_TRUE(out.solved) << "trial " << trial << ": " << out.message;
    const double tol = 1e-8 * std::max(1.0, out.impulse.cwiseAbs().maxCoeff());
    EXPECT_GE(out.impulse.minCoeff(), 0.0) << "trial " << trial;
    for (int i : out.involved) {
      const double pre = out.normal_velocity_pre(i), post = out.normal_velocity_post(i);
      const double target = pre < -1e-9 ? -e(i) * pre : 0.0;
      EXPECT_GE(post, target - tol) << "trial " << trial << ", constraint " << i;
      if (out.impulse(i) > tol) {
        EXPECT_NEAR(post, target, tol) << "trial " << trial << ", constraint " << i;
      }
    }
    const double lost = KineticEnergy(M, v) - KineticEnergy(M, out.v_post);
    EXPECT_NEAR(out.energy_loss, lost, 1e-9 * std::max(1.0, KineticEnergy(M, v))) << "trial " << trial;
    EXPECT_GE(lost, -1e-9 * std::max(1.0, KineticEnergy(M, v))) << "trial " << trial;
  }
}

TEST(MultiContactImpact, BadInputIsNamed) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2), W = Eigen::MatrixXd::Identity(2, 2);
  try {
    ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(0.5, 1.5));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "restitution[1] = 1.5. Violated constraint: 0 <= restitution <= 1.");
  }
  MultiContactImpactOptions options;
  options.lcp.tolerance = 0.0;
  try {
    ApplyMultiContactImpact(M, W, Eigen::Vector2d::Zero(), Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(0.5, 0.5), options);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "LcpOptions::tolerance = 0. Violated constraint: tolerance > 0, finite.");
  }
  EXPECT_THROW(ApplyMultiContactImpact(M, Eigen::MatrixXd::Identity(3, 2), Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(0.5, 0.5)),
               std::invalid_argument);
}

TEST(Lcp, RefusesAnIndefiniteMatrixAndSolvesTheTrivialOne) {
  Eigen::Matrix2d D;
  D << 1.0, 0.0, 0.0, -1.0;
  const LcpSolution bad = SolveLcp(D, Eigen::Vector2d(-1.0, -1.0));
  EXPECT_FALSE(bad.solved);
  EXPECT_NE(bad.message.find("Violated constraint: D = W M^-1 W^T is positive semidefinite."), std::string::npos)
      << bad.message;
  const LcpSolution none = SolveLcp(Eigen::Matrix2d::Identity(), Eigen::Vector2d(1.0, 2.0));
  ASSERT_TRUE(none.solved);
  EXPECT_EQ(none.active, 0ul);
  EXPECT_EQ(none.z, Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace hytrack
