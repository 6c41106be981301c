// The contact forces of several constraints against the statics of a rod resting on both ends,
// its lift-off under a torque, one constraint's closed form, the stabilisation's target, and the
// LCP's definition on random contact phases.

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "hytrack/models/multi_contact_force.h"

namespace hytrack {
namespace {

// A uniform rod (q = x, y, θ; m = 2 kg, L = 1.2 m, J = m L²/12) resting level on both ends,
// g1,2 = y ∓ (L/2) sin θ, under gravity and a torque τ [N m].
struct Rod {
  double m = 2.0, L = 1.2, J = 2.0 * 1.2 * 1.2 / 12.0, g = 9.81;
  Eigen::MatrixXd M() const { return Eigen::Vector3d(m, m, J).asDiagonal(); }
  Eigen::MatrixXd W() const {
    Eigen::MatrixXd w(2, 3);
    w << 0.0, 1.0, -L / 2, 0.0, 1.0, L / 2;
    return w;
  }
  Eigen::VectorXd Force(double tau) const { return Eigen::Vector3d(0.0, -m * g, tau); }
  MultiContactForceOutcome Rest(double tau) const {
    return SolveMultiContactForces(M(), W(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                   Force(tau), {0, 1});
  }
};

TEST(MultiContactForce, ALevelRodRestsOnBothEndsWithTheStaticForces) {
  const Rod rod;
  const double tau = 2.0;  // below m g L / 2: both ends stay
  const MultiContactForceOutcome out = rod.Rest(tau);
  ASSERT_TRUE(out.solved) << out.message;
  // λ1 + λ2 = m g and τ + (L/2)(λ2 − λ1) = 0.
  EXPECT_NEAR(out.lambda(0), rod.m * rod.g / 2 + tau / rod.L, 1e-12);
  EXPECT_NEAR(out.lambda(1), rod.m * rod.g / 2 - tau / rod.L, 1e-12);
  EXPECT_LT(out.acceleration.norm(), 1e-12);
  EXPECT_TRUE(out.lifting.empty());
}

TEST(MultiContactForce, ATorqueBeyondTheTippingPointLiftsOneEnd) {
  const Rod rod;
  const double tau = 20.0;  // beyond m g L / 2 = 11.77 N m
  const MultiContactForceOutcome out = rod.Rest(tau);
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_EQ(out.lifting, (std::vector<int>{1}));
  EXPECT_EQ(out.lambda(1), 0.0);
  // End 1 alone: λ1 = −W1 M⁻¹ f / (W1 M⁻¹ W1ᵀ).
  const double d11 = 1.0 / rod.m + rod.L * rod.L / (4 * rod.J);
  const double b1 = -rod.g - (rod.L / 2) * tau / rod.J;
  const double lambda1 = -b1 / d11;
  EXPECT_NEAR(out.lambda(0), lambda1, 1e-12);
  const double ay = (-rod.m * rod.g + lambda1) / rod.m, atheta = (tau - rod.L / 2 * lambda1) / rod.J;
  EXPECT_NEAR(out.normal_acceleration(0), 0.0, 1e-12);
  EXPECT_NEAR(out.normal_acceleration(1), ay + rod.L / 2 * atheta, 1e-12);
  EXPECT_GT(out.normal_acceleration(1), 0.0);
}

// One constraint: λ = −(W M⁻¹ f + Ẇ v − γ̇*) / (W M⁻¹ Wᵀ), with the stabilisation's target
// γ̇* = −2α γ − α² g reached exactly.
TEST(MultiContactForce, OneConstraintIsTheClosedFormWithItsStabilisation) {
  Eigen::MatrixXd A(2, 2);
  A << 1.5, 0.2, 0.2, 0.7;
  const Eigen::MatrixXd M = A * A.transpose();
  Eigen::MatrixXd W(1, 2);
  W << 0.6, 0.8;
  const Eigen::Vector2d f(-3.0, -12.0);
  const double g = -2e-4, gamma = 1e-3, bias = 0.05, alpha = 20.0;
  const MultiContactForceOutcome out =
      SolveMultiContactForces(M, W, Eigen::VectorXd::Constant(1, g), Eigen::VectorXd::Constant(1, gamma),
                              Eigen::VectorXd::Constant(1, bias), f, {0}, alpha);
  ASSERT_TRUE(out.solved) << out.message;
  const Eigen::VectorXd minv_wt = M.llt().solve(W.transpose());
  const double target = -2 * alpha * gamma - alpha * alpha * g;
  const double lambda = -((W * M.llt().solve(f))(0) + bias - target) / (W * minv_wt)(0);
  ASSERT_GT(lambda, 0.0);
  EXPECT_NEAR(out.lambda(0), lambda, 1e-12);
  EXPECT_NEAR(out.normal_acceleration(0), target, 1e-11);
}

TEST(MultiContactForce, RandomContactPhasesSatisfyTheLcp) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 4, m = 1 + (trial / 4) % 4;
    Eigen::MatrixXd A(n, n), W(m, n);
    Eigen::VectorXd f(n), bias(m);
    for (int i = 0; i < n; ++i) {
      f(i) = 5.0 * u(rng);
      for (int j = 0; j < n; ++j) A(i, j) = u(rng);
    }
    // More constraints than coordinates are dependent: their biases Ẇ v must then agree with
    // W (a model's do), else the LCP can be infeasible; zero does.
    for (int i = 0; i < m; ++i) {
      bias(i) = m <= n ? u(rng) : 0.0;
      for (int j = 0; j < n; ++j) W(i, j) = u(rng);
    }
    const Eigen::MatrixXd M = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    std::vector<int> all(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i) all[static_cast<std::size_t>(i)] = i;
    const MultiContactForceOutcome out =
        SolveMultiContactForces(M, W, Eigen::VectorXd::Zero(m), Eigen::VectorXd::Zero(m), bias, f, all);
    ASSERT_TRUE(out.solved) << "trial " << trial << ": " << out.message;
    const double tol = 1e-8 * std::max(1.0, out.lambda.cwiseAbs().maxCoeff());
    for (int i = 0; i < m; ++i) {
      EXPECT_GE(out.lambda(i), 0.0) << "trial " << trial;
      EXPECT_GE(out.normal_acceleration(i), -tol) << "trial " << trial << ", constraint " << i;
      EXPECT_LE(std::abs(out.lambda(i) * out.normal_acceleration(i)), tol) << "trial " << trial;
    }
    // Newton's second law with the contact forces.
    EXPECT_LT((M * out.acceleration - f - W.transpose() * out.lambda).norm(), 1e-9 * std::max(1.0, f.norm()));
  }
}

TEST(MultiContactForce, BadInputIsNamed) {
  const Rod rod;
  try {
    SolveMultiContactForces(rod.M(), rod.W(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                            rod.Force(0.0), {0, 2});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "in_contact holds 2. Violated constraint: distinct indices in [0, 2).");
  }
  EXPECT_THROW(SolveMultiContactForces(rod.M(), rod.W(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                       Eigen::Vector2d::Zero(), rod.Force(0.0), {0}, -1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
