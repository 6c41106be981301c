// The n-DOF simulator against closed forms: two uncoupled masses (one bouncing), a frictionless
// slide along the constraint, the lift-off time of a mass pushed off the floor, a converging
// computed-torque PD on a generated reference; and the arm pushed onto the floor: it bounces,
// accumulates, slides along the floor while its target moves and lifts off, with Adams and BDF
// agreeing on every event time.

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/solver/simulator.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::AnyReference;
using testing::PlantLaw;
using testing::Tight;



TEST(Simulator, TwoUncoupledMassesOneBouncingMatchTheirClosedForms) {
  // Mass 1 falls under G = 10 onto the stop q1 = 0 (ε = 0.5); mass 2 oscillates on a spring
  // (k/m = 4) and never touches anything.
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 1.0, 0.0, 0.0, 2.0).finished();
  lp.K = (MatrixXd(2, 2) << 0.0, 0.0, 0.0, 8.0).finished();
  lp.force = (VectorXd(2) << -10.0, 0.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  HybridProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(2), (VectorXd(2) << -5.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double, const VectorXd& q, const VectorXd&) {
    return VectorXd::Zero(q.size());
  });
  p.q0 = (VectorXd(2) << 5.0, 0.3).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 3.5;
  const SimulationResult r = Simulator(Tight()).Simulate(p);
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  // The 1-DOF closed form: first impact at √(2h/G) = 1 s with speed 10, then flights of
  // 2 ε^k · 10 / G, accumulating at t∞ = 1 + 2 = 3 s; the zeno_height rule (1e-6 m) ends them
  // when the next flight would rise less, and the mass rests on the stop with λ = G.
  std::vector<double> expected{1.0};
  for (double speed = 5.0; expected.size() < 40; speed *= 0.5) expected.push_back(expected.back() + 2.0 * speed / 10.0);
  const std::vector<double> impacts = r.arc.PlantImpactTimes();
  ASSERT_GE(impacts.size(), 10u);
  for (std::size_t k = 0; k < impacts.size(); ++k) EXPECT_NEAR(impacts[k], expected[k], 1e-8) << k;
  double stick = -1.0;
  for (const HybridEvent& e : r.arc.events) {
    if (e.kind == EventKind::kStick) stick = e.t;
  }
  EXPECT_NEAR(stick, 3.0, 1e-3);
  EXPECT_GE(stick, impacts.back());
  EXPECT_NEAR(r.arc.samples.back().q(0), 0.0, 1e-10);
  EXPECT_NEAR(r.arc.samples.back().lambda, 10.0, 1e-8);
  for (const ArcSample& s : r.arc.samples) {
    EXPECT_NEAR(s.q(1), 0.3 * std::cos(2.0 * s.t), 1e-8) << s.t;  // untouched by the impacts
  }
}

TEST(Simulator, SlidesFrictionlesslyAlongTheConstraintAndLiftsOffOnTime) {
  // A point mass in the plane resting on the floor y >= 0, pushed along it by a constant force
  // Fx = 2 and lifted by u_y = 3 t against G = 10: contact holds while λ = G − 3t > 0, so it
  // lifts off at t = 10/3, having slid x = v0 t + t² (m = 1).
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(2, 2);
  lp.force = (VectorXd(2) << 2.0, -10.0).finished();
  lp.w = (VectorXd(2) << 0.0, 1.0).finished();
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  HybridProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(2), (VectorXd(2) << 0.0, -5.0).finished(), 0.5);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double t, const VectorXd&, const VectorXd&) {
    return (VectorXd(2) << 0.0, 3.0 * t).finished();
  });
  p.q0 = VectorXd::Zero(2);
  p.v0 = (VectorXd(2) << 1.5, 0.0).finished();
  p.t_end = 4.0;
  const SimulationResult r = Simulator(Tight()).Simulate(p);
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  ASSERT_FALSE(r.arc.events.empty());
  EXPECT_EQ(r.arc.events.front().kind, EventKind::kStick);
  double lift_off = -1.0;
  for (const HybridEvent& e : r.arc.events) {
    if (e.kind == EventKind::kLiftOff) lift_off = e.t;
  }
  EXPECT_NEAR(lift_off, 10.0 / 3.0, 1e-8);
  for (const ArcSample& s : r.arc.samples) {
    if (s.t > lift_off) break;
    EXPECT_NEAR(s.q(0), 1.5 * s.t + s.t * s.t, 1e-8) << s.t;
    EXPECT_NEAR(s.q(1), 0.0, 1e-10) << s.t;
    EXPECT_NEAR(s.lambda, 10.0 - 3.0 * s.t, 1e-8) << s.t;
  }
  EXPECT_LT(r.contact_gap_drift, 1e-10);
  EXPECT_LT(r.contact_velocity_drift, 1e-9);
}

TEST(Simulator, ComputedTorquePdConvergesOnTheArmsGeneratedReference) {
  auto arm = std::make_shared<PlanarArm>();
  PeriodicReferenceOptions o;
  o.q_impact = (VectorXd(2) << 0.6, -1.2).finished();
  o.v_pre = (VectorXd(2) << -2.0, 0.0).finished();
  o.period = 0.5;
  HybridProblem p;
  p.model = arm;
  const auto reference = std::make_shared<PeriodicImpactingReference>(arm, o);
  p.reference = reference;
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  p.q0 = (VectorXd(2) << 0.62, -1.21).finished();
  p.v0 = reference->v_post();
  p.t_end = 4.8;  // between impacts: at 5.0 = 10 T the horizon would cut a pair in two
  for (ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    p.reference_source = source;
    const SimulationResult r = Simulator(Tight()).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    const std::vector<double> ref = r.arc.ReferenceImpactTimes(), plant = r.arc.PlantImpactTimes();
    ASSERT_GE(ref.size(), 9u);
    ASSERT_GE(plant.size(), 9u);
    // The impact times converge: the last plant impact within 1e-6 s of the reference's.
    double nearest = 1e9;
    for (double t : ref) nearest = std::min(nearest, std::fabs(t - plant.back()));
    EXPECT_LT(nearest, 1e-6);
    // Away from the impacts the plant is on the reference.
    const ArcSample& end = r.arc.samples.back();
    EXPECT_LT((end.q - end.r_q).norm(), 1e-6);
  }
}

// The arm pushed onto the floor by a joint PD with gravity compensation towards a target below
// the floor that moves along it: it bounces, its impacts accumulate, it slides along the floor
// while the target moves, and lifts off when the target rises above the floor.
SimulationResult PushedArm(IntegrationMethod method) {
  PlanarArmParameters ap;
  ap.restitution = 0.5;
  auto arm = std::make_shared<PlanarArm>(ap);
  HybridProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
  p.reference_source = ReferenceSource::kClosedForm;  // its impacts exactly at k/2, under both methods
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel& m, double t, const VectorXd& q, const VectorXd& v) {
    // Target: θ2 = −2 θ1 + δ puts the tip at about l δ cos θ1 / 2 above the floor (equal links):
    // δ = −0.05 (1 cm below it) while θ1 sweeps from 0.7 to 0.4, then δ = 0.2 (above it).
    const double theta1 = 0.7 - 0.1 * std::min(t, 3.0);
    const double s = std::clamp((t - 3.0) / 0.2, 0.0, 1.0);
    const double delta = -0.05 + 0.25 * s * s * (3.0 - 2.0 * s);  // smoothstep: the law stays C¹ in t
    const VectorXd target = (VectorXd(2) << theta1, -2.0 * theta1 + delta).finished();
    VectorXd h;
    m.CalcBiasTerm(t, q, VectorXd::Zero(2), &h);  // gravity
    return (h + 30.0 * (target - q) - 4.0 * v).eval();
  });
  p.q0 = (VectorXd(2) << 0.75, -1.2).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 4.0;
  SimulatorOptions o = Tight(method);
  o.rtol = o.atol = 1e-12;
  return Simulator(o).Simulate(p);
}

TEST(Simulator, ArmBouncesAccumulatesSlidesAndLiftsOffAlikeUnderAdamsAndBdf) {
  const SimulationResult adams = PushedArm(IntegrationMethod::kAdams);
  const SimulationResult bdf = PushedArm(IntegrationMethod::kBdf);
  ASSERT_TRUE(adams.ReachedEnd()) << adams.message;
  ASSERT_TRUE(bdf.ReachedEnd()) << bdf.message;
  int impacts = 0, sticks = 0, lift_offs = 0;
  for (const HybridEvent& e : adams.arc.events) {
    impacts += e.kind == EventKind::kImpact && e.copy == EventCopy::kPlant;
    sticks += e.kind == EventKind::kStick;
    lift_offs += e.kind == EventKind::kLiftOff;
  }
  EXPECT_GE(impacts, 3);
  EXPECT_EQ(sticks, 1);
  EXPECT_EQ(lift_offs, 1);
  // While in contact the tip slides along the floor: the shoulder angle keeps changing.
  double first = 0.0, last = 0.0;
  bool seen = false;
  for (const ArcSample& s : adams.arc.samples) {
    if (!s.contact) continue;
    if (!seen) first = s.q(0);
    seen = true;
    last = s.q(0);
    EXPECT_NEAR(s.gap, 0.0, 1e-9);
    EXPECT_GE(s.lambda, -1e-9);
  }
  EXPECT_TRUE(seen);
  EXPECT_GT(std::fabs(last - first), 0.05);
  ASSERT_EQ(adams.arc.events.size(), bdf.arc.events.size());
  for (std::size_t k = 0; k < adams.arc.events.size(); ++k) {
    EXPECT_EQ(adams.arc.events[k].kind, bdf.arc.events[k].kind) << k;
    EXPECT_NEAR(adams.arc.events[k].t, bdf.arc.events[k].t, 1e-8) << k << " " << ToString(adams.arc.events[k].kind);
  }
}

// A joint PD towards a set point, u = −K_p (q − q*) − K_d v: affine in the state and constant in
// time, so method affine applies with a linear model.
class SetPointPd final : public TrackingLaw {
 public:
  SetPointPd(VectorXd kp, VectorXd kd, VectorXd target) : kp_(std::move(kp)), kd_(std::move(kd)), target_(std::move(target)) {}
  std::string Name() const override { return "set-point-pd"; }
  bool IsAffine() const override { return true; }
  bool NeedsReference() const override { return false; }
  void Control(const LawInput& in, int, Eigen::Ref<VectorXd> u) const override {
    u = -kp_.cwiseProduct(in.q - target_) - kd_.cwiseProduct(in.v);
  }

 private:
  VectorXd kp_, kd_, target_;
};

// Two masses (M = diag(1, 0.5)) joined by a spring of 20 N/m, under gravity, mass 1 against a
// stop q1 = 0 and pushed below it by the PD (target −0.2): it bounces, its impacts accumulate,
// it rests on the stop while mass 2 rises from −1 towards its target 6 (the motion along the
// constraint), and lifts off where λ = 0: the spring's pull 20 (q2 − q1) equals the push
// 9.81 + 10·(q1 + 0.2) at q1 = 0, v1 = 0, i.e. q2 = 11.81/20. Adams, BDF and the exact affine
// flow agree on every event to 1e-8.
TEST(Simulator, LinearModelBouncesRestsAndLiftsOffAlikeUnderAdamsBdfAndAffine) {
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 1.0, 0.0, 0.0, 0.5).finished();
  lp.K = (MatrixXd(2, 2) << 20.0, -20.0, -20.0, 20.0).finished();
  lp.force = (VectorXd(2) << -9.81, -4.905).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  HybridProblem p;
  p.model = model;
  p.reference = AnyReference(model, (VectorXd(2) << 0.0, 0.2).finished(), (VectorXd(2) << -1.5, 0.0).finished(), 0.6);
  p.law = std::make_shared<SetPointPd>((VectorXd(2) << 10.0, 4.0).finished(), (VectorXd(2) << 2.0, 4.0).finished(),
                                       (VectorXd(2) << -0.2, 6.0).finished());
  p.q0 = (VectorXd(2) << 0.05, -1.0).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 1.0;
  std::vector<SimulationResult> runs;
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kBdf, IntegrationMethod::kAffine}) {
    runs.push_back(Simulator(Tight(m)).Simulate(p));
    ASSERT_TRUE(runs.back().ReachedEnd()) << ToString(m) << ": " << runs.back().message;
  }
  int impacts = 0, sticks = 0, lift_offs = 0;
  double lift_off_q2 = 0.0;
  for (const HybridEvent& e : runs[0].arc.events) {
    impacts += e.kind == EventKind::kImpact && e.copy == EventCopy::kPlant;
    sticks += e.kind == EventKind::kStick;
    lift_offs += e.kind == EventKind::kLiftOff;
  }
  EXPECT_GE(impacts, 3);
  EXPECT_EQ(sticks, 1);
  EXPECT_EQ(lift_offs, 1);
  double q2_first = -1.0, q2_last = -1.0;
  for (const ArcSample& s : runs[0].arc.samples) {
    if (!s.contact) continue;
    if (q2_first < 0.0) q2_first = s.q(1);
    q2_last = s.q(1);
    EXPECT_NEAR(s.q(0), 0.0, 1e-9);
    EXPECT_GE(s.lambda, -1e-9);
  }
  for (const HybridEvent& e : runs[0].arc.events) {
    if (e.kind == EventKind::kLiftOff) lift_off_q2 = e.pre.q(1);
  }
  EXPECT_GT(q2_last - q2_first, 0.1);  // mass 2 moves while mass 1 rests
  EXPECT_NEAR(lift_off_q2, 11.81 / 20.0, 1e-6);
  for (std::size_t m = 1; m < runs.size(); ++m) {
    ASSERT_EQ(runs[0].arc.events.size(), runs[m].arc.events.size()) << m;
    for (std::size_t k = 0; k < runs[0].arc.events.size(); ++k) {
      EXPECT_EQ(runs[0].arc.events[k].kind, runs[m].arc.events[k].kind) << m << " " << k;
      EXPECT_NEAR(runs[0].arc.events[k].t, runs[m].arc.events[k].t, 1e-8) << m << " " << k;
    }
  }
  // A law that is not declared affine is refused under affine, naming the rule.
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double, const VectorXd& q, const VectorXd&) {
    return VectorXd::Zero(q.size());
  });
  try {
    Simulator(Tight(IntegrationMethod::kAffine)).Simulate(p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("method = affine. Violated constraint:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the law 'plant-law' is not affine"), std::string::npos) << e.what();
  }
}

// A plant that starts on the constraint moving into it (g_N = 0, γ = −2 < 0) is in the jump set:
// it jumps at t0, before the first segment, under both methods.
TEST(Simulator, AStartOnTheConstraintMovingIntoItJumpsAtOnce) {
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 1.0, 0.0, 0.0, 2.0).finished();
  lp.force = (VectorXd(2) << -10.0, 0.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kAffine}) {
    SCOPED_TRACE(ToString(m));
    HybridProblem p;
    p.model = model;
    p.reference = AnyReference(model, VectorXd::Zero(2), (VectorXd(2) << -5.0, 0.0).finished(), 0.5);
    p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 0.0, 0.0));
    p.q0 = VectorXd::Zero(2);
    p.v0 = (VectorXd(2) << -2.0, 0.3).finished();
    p.t_end = 0.3;
    SimulatorOptions o = Tight(m);
    const SimulationResult r = Simulator(o).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    ASSERT_FALSE(r.arc.events.empty());
    EXPECT_EQ(r.arc.events.front().t, 0.0);
    EXPECT_EQ(r.arc.events.front().copy, EventCopy::kPlant);
    EXPECT_EQ(r.arc.events.front().value, -2.0);  // the normal velocity before
    // The initial row, the rows before and after the jump, all at t0: v⁻ and v⁺ = (1, 0.3)
    // (ε = 0.5, W = e1).
    ASSERT_GE(r.arc.samples.size(), 3u);
    EXPECT_EQ(r.arc.samples[1].kind, SampleKind::kPreJump);
    EXPECT_EQ(r.arc.samples[1].v(0), -2.0);
    const ArcSample& post = r.arc.samples[2];
    EXPECT_EQ(post.kind, SampleKind::kPostJump);
    EXPECT_EQ(post.t, 0.0);
    EXPECT_EQ(post.j_x, 1);
    EXPECT_NEAR(post.v(0), 1.0, 1e-15);
    EXPECT_NEAR(post.v(1), 0.3, 1e-15);
  }
}

TEST(Simulator, RefusesBadInputBeforeRunning) {
  auto arm = std::make_shared<PlanarArm>();
  HybridProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  p.q0 = (VectorXd(2) << -0.3, 0.0).finished();  // the tip below the floor
  p.v0 = VectorXd::Zero(2);
  try {
    Simulator().Simulate(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q0 = [-0.3, 0]. Violated constraint: outside the constraint"), std::string::npos) << e.what();
  }
  p.q0 = VectorXd::Zero(3);
  EXPECT_THROW(Simulator().Simulate(p), std::invalid_argument);
  p.q0 = (VectorXd(2) << 0.6, -1.0).finished();
  auto refused = [&](const std::string& says) {
    try {
      Simulator().Simulate(p);
      ADD_FAILURE() << "accepted; expected " << says;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  p.implementation.sample_period = 0.01;
  p.implementation.delay = 0.02;
  refused("ImplementationOptions::delay = 0.02. Violated constraint: 0 <= delay <= sample_period = 0.01");
  p.implementation.delay = 0.0;
  p.implementation.u_max = VectorXd::Constant(3, 1.0);
  refused("ImplementationOptions::u_max = [1, 1, 1]. Violated constraint: one bound per input (2)");
  p.implementation.u_max = (VectorXd(2) << 1.0, 0.0).finished();
  refused("every bound > 0");
  p.implementation.u_max.resize(0);
  p.implementation.sample_period = 0.0;
  p.implementation.noise_std = VectorXd::Constant(4, 0.1);
  refused("noise only with sample_period > 0");
  p.implementation.noise_std = VectorXd::Constant(2, 0.1);
  refused("2n = 4 deviations");
  p.implementation.noise_std.resize(0);
  const auto reference = p.reference;
  LinearMechanicalParameters ball;
  ball.M = MatrixXd::Identity(1, 1);
  ball.w = VectorXd::Ones(1);
  p.reference = AnyReference(std::make_shared<LinearMechanicalModel>(ball), VectorXd::Zero(1), VectorXd::Constant(1, -1.0), 1.0);
  refused("HybridProblem::reference = one of 1 DOF. Violated constraint: n = 2 as the model");
  p.reference = reference;
  p.q0 = (VectorXd(2) << 0.6, -1.0).finished();
  SimulatorOptions affine;
  affine.method = IntegrationMethod::kAffine;
  EXPECT_THROW(Simulator{affine}.Simulate(p), std::invalid_argument);  // the arm is not affine
}

}  // namespace
}  // namespace hytrack
