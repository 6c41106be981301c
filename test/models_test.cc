// The n-DOF models and the impact law against closed forms and the Euler–Lagrange equations:
// the arm's M and h from a Lagrangian written from its kinematics alone, W and Ẇv by finite
// differences, Newton's law's energy loss and normal velocity, the contact force.

#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "hytrack/models/callable_mechanical_model.h"
#include "hytrack/models/expression_mechanical_model.h"
#include "hytrack/models/impact_configuration.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/models/urdf_arm.h"
#include "hytrack/scenario/scenario_document.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::VectorXd;

PlanarArmParameters UnevenArm() {
  PlanarArmParameters p;
  p.l1 = 0.7;
  p.l2 = 0.45;
  p.m1 = 1.3;
  p.m2 = 0.8;
  p.lc1 = 0.3;
  p.lc2 = 0.2;
  p.I1 = 0.05;
  p.I2 = 0.02;
  p.gravity = 9.81;
  return p;
}

// The arm's Lagrangian T − U from the positions of its centres of mass, their velocities (the
// time derivatives of those positions) and the links' angular velocities: nothing of
// PlanarArm's M, C or G is used.
double Lagrangian(const PlanarArmParameters& p, const VectorXd& q, const VectorXd& v) {
  const double a1 = q(0), a12 = q(0) + q(1), w1 = v(0), w12 = v(0) + v(1);
  Eigen::Vector4d c, rate;  // (x, y) of the first centre, then of the second
  c << p.lc1 * std::cos(a1), p.lc1 * std::sin(a1), p.l1 * std::cos(a1) + p.lc2 * std::cos(a12),
      p.l1 * std::sin(a1) + p.lc2 * std::sin(a12);
  rate << -p.lc1 * std::sin(a1) * w1, p.lc1 * std::cos(a1) * w1,
      -p.l1 * std::sin(a1) * w1 - p.lc2 * std::sin(a12) * w12, p.l1 * std::cos(a1) * w1 + p.lc2 * std::cos(a12) * w12;
  const double T = 0.5 * p.m1 * rate.head<2>().squaredNorm() + 0.5 * p.I1 * v(0) * v(0) +
                   0.5 * p.m2 * rate.tail<2>().squaredNorm() + 0.5 * p.I2 * (v(0) + v(1)) * (v(0) + v(1));
  const double U = p.gravity * (p.m1 * c(1) + p.m2 * c(3));
  return T - U;
}

TEST(Models, PlanarArmFollowsItsLagrangian) {
  const PlanarArmParameters p = UnevenArm();
  const PlanarArm arm(p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  for (int trial = 0; trial < 20; ++trial) {
    const VectorXd q = (VectorXd(2) << angle(rng), angle(rng)).finished();
    const VectorXd v = (VectorXd(2) << rate(rng), rate(rng)).finished();
    MatrixXd M;
    VectorXd h;
    arm.CalcMassMatrix(q, &M);
    arm.CalcBiasTerm(0.0, q, v, &h);
    // M = ∂²L/∂v²; h = (∂²L/∂v∂q) v − ∂L/∂q, so that d/dt ∂L/∂v − ∂L/∂q = M v̇ + h.
    const double d = 1e-4;
    auto dL_dv = [&](const VectorXd& qq, const VectorXd& vv, int i) {
      VectorXd e = VectorXd::Zero(2);
      e(i) = d;
      return (Lagrangian(p, qq, vv + e) - Lagrangian(p, qq, vv - e)) / (2.0 * d);
    };
    MatrixXd M_fd(2, 2), mixed(2, 2);
    VectorXd dL_dq(2);
    for (int j = 0; j < 2; ++j) {
      VectorXd e = VectorXd::Zero(2);
      e(j) = d;
      for (int i = 0; i < 2; ++i) {
        M_fd(i, j) = (dL_dv(q, v + e, i) - dL_dv(q, v - e, i)) / (2.0 * d);
        mixed(i, j) = (dL_dv(q + e, v, i) - dL_dv(q - e, v, i)) / (2.0 * d);  // ∂²L/∂v_i∂q_j
      }
      dL_dq(j) = (Lagrangian(p, q + e, v) - Lagrangian(p, q - e, v)) / (2.0 * d);
    }
    const VectorXd h_fd = mixed * v - dL_dq;
    EXPECT_LT((M - M_fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial << "\n" << M << "\n" << M_fd;
    EXPECT_LT((h - h_fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + h.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(Models, GapJacobianAndBiasAreTheDerivativesOfTheGap) {
  const PlanarArm arm(UnevenArm());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  for (int trial = 0; trial < 20; ++trial) {
    const VectorXd q = (VectorXd(2) << angle(rng), angle(rng)).finished();
    const VectorXd v = (VectorXd(2) << rate(rng), rate(rng)).finished();
    RowVectorXd W;
    arm.CalcGapJacobian(q, &W);
    const double s = 1e-5;
    for (int j = 0; j < 2; ++j) {
      VectorXd e = VectorXd::Zero(2);
      e(j) = s;
      EXPECT_NEAR(W(j), (arm.CalcGap(q + e) - arm.CalcGap(q - e)) / (2.0 * s), 1e-9);
    }
    // Ẇ v = d²/ds² g_N(q + s v) at s = 0.
    const double second = (arm.CalcGap(q + s * v) - 2.0 * arm.CalcGap(q) + arm.CalcGap(q - s * v)) / (s * s);
    EXPECT_NEAR(arm.CalcGapBias(q, v), second, 1e-4 * (1.0 + std::fabs(second)));
  }
  // The end effector is the gap's point: base on the floor, stretched out horizontally.
  EXPECT_NEAR(arm.CalcGap((VectorXd(2) << 0.0, 0.0).finished()), 0.0, 1e-15);
  EXPECT_NEAR(arm.EndEffector((VectorXd(2) << 0.0, 0.0).finished())(0), 0.7 + 0.45, 1e-15);
}

TEST(ImpactLaw, RemovesTheClosedFormEnergyAndReversesTheNormalVelocity) {
  const PlanarArm arm(UnevenArm());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0), eps(0.05, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const VectorXd q = (VectorXd(2) << angle(rng), angle(rng)).finished();
    const VectorXd v = (VectorXd(2) << rate(rng), rate(rng)).finished();
    const double e = eps(rng);
    const ImpactOutcome out = ApplyImpactLaw(arm, q, v, e);
    RowVectorXd W;
    arm.CalcGapJacobian(q, &W);
    MatrixXd M;
    arm.CalcMassMatrix(q, &M);
    const double wmw = W.dot(M.ldlt().solve(W.transpose()));
    const double loss = KineticEnergy(arm, q, v) - KineticEnergy(arm, q, out.v_post);
    const double expected = (1.0 - e * e) * out.normal_velocity_pre * out.normal_velocity_pre / (2.0 * wmw);
    EXPECT_NEAR(loss, expected, 1e-12 * (1.0 + KineticEnergy(arm, q, v))) << "trial " << trial;
    EXPECT_NEAR(out.energy_loss, expected, 1e-12 * (1.0 + expected));
    EXPECT_NEAR(W.dot(out.v_post), -e * W.dot(v), 1e-12 * (1.0 + std::fabs(W.dot(v))));
    // Every direction z of motion along the constraint (W z = 0) keeps its momentum zᵀ M v.
    // (Fixed-size vectors: GCC 12's -Warray-bounds misreads the dynamic-size version.)
    const Eigen::Vector2d z(-W(1), W(0));
    const Eigen::Vector2d p_post = M * out.v_post, p_pre = M * v;  // momenta
    EXPECT_NEAR(z.dot(p_post), z.dot(p_pre), 1e-11 * (1.0 + std::fabs(z.dot(p_pre))));
  }
}

TEST(ImpactLaw, TwoUncoupledMassesBounceOnlyTheOneAtTheStop) {
  LinearMechanicalParameters p;
  p.M = (MatrixXd(2, 2) << 2.0, 0.0, 0.0, 5.0).finished();
  p.w = (VectorXd(2) << 1.0, 0.0).finished();
  p.restitution = 0.6;
  const LinearMechanicalModel model(p);
  const VectorXd q = VectorXd::Zero(2);
  const VectorXd v = (VectorXd(2) << -3.0, 1.7).finished();
  const ImpactOutcome out = ApplyImpactLaw(model, q, v, 0.6);
  EXPECT_DOUBLE_EQ(out.v_post(0), 1.8);  // the 1-DOF law (1b): −ε x2
  EXPECT_DOUBLE_EQ(out.v_post(1), 1.7);  // untouched
  // ε = 1: the M-reflection keeps the kinetic energy.
  const ImpactOutcome elastic = ApplyImpactLaw(PlanarArm(), (VectorXd(2) << 0.3, -0.9).finished(),
                                               (VectorXd(2) << -1.0, 2.0).finished(), 1.0);
  EXPECT_NEAR(elastic.energy_loss, 0.0, 1e-15);
}

TEST(ImpactLaw, ContactForceIsThePapersForOneDofAndKeepsTheArmOnTheFloor) {
  // n = 1, M = 1, W = 1, h = G (f = −G): λ = −(f + u) = G − u, the paper's (2).
  LinearMechanicalParameters p;
  p.M = MatrixXd::Identity(1, 1);
  p.force = (VectorXd(1) << -10.0).finished();
  p.w = VectorXd::Ones(1);
  const LinearMechanicalModel ball(p);
  const VectorXd zero = VectorXd::Zero(1);
  EXPECT_DOUBLE_EQ(ContactForce(ball, 0.0, zero, zero, (VectorXd(1) << 3.0).finished()), 7.0);
  // The arm in contact: the normal acceleration W v̇ + Ẇ v vanishes.
  const PlanarArm arm(UnevenArm());
  const VectorXd q = (VectorXd(2) << 0.4, -1.1).finished();  // not necessarily on the floor: the algebra holds anywhere
  RowVectorXd W;
  arm.CalcGapJacobian(q, &W);
  const VectorXd v = (VectorXd(2) << W(1), -W(0)).finished();  // W v = 0
  double lambda = 0.0;
  const VectorXd a = Acceleration(arm, 0.0, q, v, (VectorXd(2) << 1.0, -2.0).finished(), true, &lambda);
  EXPECT_NEAR(W.dot(a) + arm.CalcGapBias(q, v), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(lambda, ContactForce(arm, 0.0, q, v, (VectorXd(2) << 1.0, -2.0).finished()));
}

// For a plane g_N = wᵀq − c, the minimum-norm Newton step is the orthogonal projection.
TEST(ImpactConfiguration, IsTheOrthogonalProjectionOntoAPlane) {
  LinearMechanicalParameters p;
  p.M = MatrixXd::Identity(3, 3);
  p.w = (VectorXd(3) << 1.0, -2.0, 0.5).finished();
  p.c = 0.3;
  const LinearMechanicalModel model(p);
  const VectorXd guess = (VectorXd(3) << 0.7, 0.1, -0.4).finished();
  const ImpactConfiguration c = SolveImpactConfiguration(model, guess);
  ASSERT_TRUE(c.converged);
  const VectorXd projection = guess - (p.w.dot(guess) - p.c) / p.w.squaredNorm() * p.w;
  EXPECT_LE((c.q - projection).norm(), 1e-15);
  EXPECT_LE(std::fabs(c.gap), 1e-12);
  EXPECT_THROW(SolveImpactConfiguration(model, VectorXd::Zero(2)), std::invalid_argument);
}

// On the arm's curved constraint (the tip's height) q* lies on it, and near it q* − guess is
// normal to it (first-order nearest point).
TEST(ImpactConfiguration, LandsOnTheArmsFloorAlongItsNormal) {
  const PlanarArm arm;
  for (const VectorXd& guess : {(VectorXd(2) << 0.6, -1.0).finished(), (VectorXd(2) << 0.3, -0.55).finished(),
                                (VectorXd(2) << -0.2, 0.5).finished()}) {
    const ImpactConfiguration c = SolveImpactConfiguration(arm, guess);
    ASSERT_TRUE(c.converged) << guess.transpose();
    EXPECT_LE(std::fabs(arm.CalcGap(c.q)), 1e-12);
    const VectorXd d = c.q - guess, n = c.W.transpose() / c.W.norm();
    EXPECT_GE(std::fabs(d.dot(n)), (1.0 - 0.05) * d.norm()) << guess.transpose();
  }
}

TEST(ImpactLaw, RefusesAMassMatrixThatIsNotPositiveDefiniteAndAZeroGradient) {
  LinearMechanicalParameters p;
  p.M = (MatrixXd(2, 2) << 1.0, 2.0, 2.0, 1.0).finished();
  p.w = (VectorXd(2) << 1.0, 0.0).finished();
  try {
    LinearMechanicalModel bad(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("M is positive definite"), std::string::npos) << e.what();
  }
  p.M = MatrixXd::Identity(2, 2);
  p.w = VectorXd::Zero(2);
  EXPECT_THROW(LinearMechanicalModel zero(p), std::invalid_argument);
  p.w = VectorXd::Ones(3);
  try {
    LinearMechanicalModel wrong(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("w = a vector of length 3"), std::string::npos) << e.what();
  }
  // The arm's gradient vanishes where both links point straight up or down: W = 0 there.
  PlanarArmParameters folded;
  folded.l1 = folded.l2 = 0.5;
  const PlanarArm arm(folded);
  const VectorXd up = (VectorXd(2) << M_PI / 2.0, 0.0).finished();
  try {
    ApplyImpactLaw(arm, up, (VectorXd(2) << -1.0, 0.0).finished(), 0.5);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("W != 0"), std::string::npos) << e.what();
  }
  PlanarArmParameters negative;
  negative.lc1 = -0.1;
  EXPECT_THROW(PlanarArm{negative}, std::invalid_argument);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// Two implementations of one 2-DOF model give the same M, h, g_N and W to `tolerance` (relative
// to 1 + the size of the values) and the same Ẇv to `bias_tolerance`, at `trials` seeded random
// states.
void ExpectSameModel(const MechanicalModel& a, const MechanicalModel& b, unsigned seed, int trials, double tolerance,
                     double bias_tolerance) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const VectorXd q = (VectorXd(2) << angle(rng), angle(rng)).finished();
    const VectorXd v = (VectorXd(2) << rate(rng), rate(rng)).finished();
    MatrixXd Ma, Mb;
    VectorXd ha, hb;
    RowVectorXd Wa, Wb;
    a.CalcMassMatrix(q, &Ma);
    b.CalcMassMatrix(q, &Mb);
    a.CalcBiasTerm(0.0, q, v, &ha);
    b.CalcBiasTerm(0.0, q, v, &hb);
    a.CalcGapJacobian(q, &Wa);
    b.CalcGapJacobian(q, &Wb);
    EXPECT_LT((Ma - Mb).cwiseAbs().maxCoeff(), tolerance) << Ma << "\n" << Mb;
    EXPECT_LT((ha - hb).cwiseAbs().maxCoeff(), tolerance * (1.0 + hb.cwiseAbs().maxCoeff())) << ha << "\n" << hb;
    EXPECT_NEAR(a.CalcGap(q), b.CalcGap(q), tolerance);
    EXPECT_LT((Wa - Wb).cwiseAbs().maxCoeff(), tolerance);
    EXPECT_NEAR(a.CalcGapBias(q, v), b.CalcGapBias(q, v), bias_tolerance * (1.0 + std::fabs(b.CalcGapBias(q, v))));
  }
}

UrdfArmOptions TwoLinkUrdf() {
  UrdfArmOptions o;
  o.path = std::string(HYTRACK_SOURCE_DIR) + "/examples/urdf/two_link_arm.urdf";
  o.tip_link = "tool";
  o.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  return o;
}

// Two independent implementations check each other: the URDF of the two-link arm through
// urdfdom and KDL's recursive algorithms against PlanarArm's closed forms.
TEST(UrdfArm, TwoLinkUrdfEqualsTheBuiltInPlanarArm) {
  const UrdfArm urdf(TwoLinkUrdf());
  const PlanarArm arm;  // l = 0.5, m = 1, uniform links, g = 9.81
  ASSERT_EQ(urdf.num_dofs(), 2);
  // KDL's recursions against the closed forms: to rounding, Ẇv included.
  ExpectSameModel(urdf, arm, 17, 50, 1e-12, 1e-11);
}

TEST(UrdfArm, ThreeLinkArmLoadsAndBadInputIsNamed) {
  UrdfArmOptions o = TwoLinkUrdf();
  o.path = std::string(HYTRACK_SOURCE_DIR) + "/examples/urdf/three_link_arm.urdf";
  const UrdfArm three(o);
  EXPECT_EQ(three.num_dofs(), 3);
  const VectorXd zero = VectorXd::Zero(3);
  EXPECT_NEAR(three.CalcGap(zero), 0.0, 1e-15);  // stretched out along the floor
  MatrixXd M;
  three.CalcMassMatrix((VectorXd(3) << 0.3, -0.4, 0.8).finished(), &M);
  std::string error;
  EXPECT_TRUE(CheckMassMatrix(M, "M", &error)) << error;
  auto refused = [](UrdfArmOptions bad) {
    try {
      UrdfArm arm(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  UrdfArmOptions unknown = TwoLinkUrdf();
  unknown.tip_link = "gripper";
  EXPECT_NE(refused(unknown).find("tip_link = 'gripper'. Violated constraint: a link of the URDF"), std::string::npos)
      << refused(unknown);
  UrdfArmOptions missing = TwoLinkUrdf();
  missing.path = "/nonexistent.urdf";
  EXPECT_NE(refused(missing).find("cannot be read"), std::string::npos);
  const std::string garbage = ::testing::TempDir() + "/garbage.urdf";
  std::ofstream(garbage) << "<robot name='x'><link name='a'/><joint name='j' type='revolute'>";
  UrdfArmOptions broken = TwoLinkUrdf();
  broken.path = garbage;
  EXPECT_NE(refused(broken).find("not a valid URDF"), std::string::npos) << refused(broken);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

TEST(Models, ArmAsExpressionsIsTheBuiltInArm) {
  const std::string file = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/arm-expressions.yaml";
  const Scenario text = LoadScenarioFile(file);
  const MechanicalModel& model = *text.model;
  const PlanarArm arm;
  // The same formulas through muparser: to rounding; Ẇv is a central difference of the given W.
  ExpectSameModel(model, arm, 23, 20, 1e-12, 1e-6);
  // Without W, g_N is differentiated numerically.
  ExpressionModelDefinition d;
  d.n = 2;
  d.mass = {"1", "0", "0", "1"};
  d.bias = {"0", "9.81"};
  d.gap = "0.5*sin(q1) + 0.5*sin(q1 + q2)";
  const ExpressionMechanicalModel numeric(d);
  const VectorXd q = (VectorXd(2) << 0.4, -0.9).finished();
  RowVectorXd W1, W2;
  numeric.CalcGapJacobian(q, &W1);
  arm.CalcGapJacobian(q, &W2);
  EXPECT_LT((W1 - W2).cwiseAbs().maxCoeff(), 1e-9);
  // A W that is not g_N's derivative is refused, naming the entry.
  d.gap_jacobian = {"0.5*cos(q1) + 0.5*cos(q1 + q2)", "0.5*cos(q1)"};
  try {
    ExpressionMechanicalModel wrong(d);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model.W[1] = '0.5*cos(q1)'. Violated constraint: the derivative of g_N with respect to q2"),
              std::string::npos)
        << e.what();
  }
  d.gap_jacobian.clear();
  d.bias = {"0", "G"};
  try {
    ExpressionMechanicalModel undefined(d);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model.h[1] = 'G'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("declare it under constants:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// The linear two-mass model written as callables equals LinearMechanicalModel: M, h, g_N, W
// given, and W and Ẇv by central differences when W is not given.
TEST(CallableMechanicalModel, EqualsTheLinearModelItDescribes) {
  LinearMechanicalParameters lp;
  lp.M = (Eigen::MatrixXd(2, 2) << 1.0, 0.2, 0.2, 0.5).finished();
  lp.C = (Eigen::MatrixXd(2, 2) << 0.1, 0.0, 0.0, 0.05).finished();
  lp.K = (Eigen::MatrixXd(2, 2) << 60.0, -20.0, -20.0, 20.0).finished();
  lp.force = (Eigen::VectorXd(2) << -9.81, -4.905).finished();
  lp.w = (Eigen::VectorXd(2) << 1.0, 0.5).finished();
  lp.c = 0.1;
  const LinearMechanicalModel linear(lp);
  CallableModelDefinition d;
  d.n = 2;
  d.mass = [&](const Eigen::VectorXd&) { return Eigen::MatrixXd(lp.M); };
  d.bias = [&](double, const Eigen::VectorXd& q, const Eigen::VectorXd& v) { return Eigen::VectorXd(lp.C * v + lp.K * q - lp.force); };
  d.gap = [&](const Eigen::VectorXd& q) { return lp.w.dot(q) - lp.c; };
  CallableModelDefinition with_w = d;
  with_w.gap_jacobian = [&](const Eigen::VectorXd&) { return Eigen::VectorXd(lp.w); };
  for (const CallableModelDefinition& def : {d, with_w}) {
    const CallableMechanicalModel callable(def);
    const Eigen::VectorXd q = (Eigen::VectorXd(2) << 0.3, -0.7).finished(), v = (Eigen::VectorXd(2) << 1.5, 2.0).finished();
    Eigen::MatrixXd Ma, Mb;
    Eigen::VectorXd ha, hb;
    Eigen::RowVectorXd Wa, Wb;
    linear.CalcMassMatrix(q, &Ma);
    callable.CalcMassMatrix(q, &Mb);
    linear.CalcBiasTerm(0.0, q, v, &ha);
    callable.CalcBiasTerm(0.0, q, v, &hb);
    linear.CalcGapJacobian(q, &Wa);
    callable.CalcGapJacobian(q, &Wb);
    EXPECT_EQ(Ma, Mb);
    EXPECT_EQ(ha, hb);
    EXPECT_DOUBLE_EQ(linear.CalcGap(q), callable.CalcGap(q));
    EXPECT_LT((Wa - Wb).norm(), 1e-8);
    EXPECT_NEAR(callable.CalcGapBias(q, v), 0.0, 1e-6);  // W constant: Ẇv = 0
  }
  CallableModelDefinition wrong = with_w;
  wrong.gap_jacobian = [](const Eigen::VectorXd&) { return Eigen::VectorXd(Eigen::Vector2d(1.0, 0.0)); };
  try {
    CallableMechanicalModel bad(wrong);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CallableModelDefinition::gap_jacobian = W[1]. Violated constraint: the derivative of g_N with respect to q2"),
              std::string::npos) << e.what();
  }
  CallableModelDefinition no_mass = d;
  no_mass.mass = nullptr;
  EXPECT_THROW(CallableMechanicalModel{no_mass}, std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
