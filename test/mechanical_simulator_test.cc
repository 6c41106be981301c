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
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/solver/mechanical_simulator.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// u(t) given as a function of t and the plant only: open-loop inputs and joint-space PDs.
class PlantLaw final : public MechanicalTrackingLaw {
 public:
  using Function = std::function<VectorXd(const MechanicalModel&, double, const VectorXd&, const VectorXd&)>;
  explicit PlantLaw(Function f) : f_(std::move(f)) {}
  std::string Name() const override { return "plant-law"; }
  VectorXd Control(const MechanicalModel& m, double t, const VectorXd&, const VectorXd&, const VectorXd&,
                   const PlantTerms& x) const override {
    return f_(m, t, x.q, x.v);
  }

 private:
  Function f_;
};

SimulatorOptions Tight(IntegrationMethod method = IntegrationMethod::kAdams) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.output_dt = 0.01;
  return o;
}

// A reference the open-loop tests do not use but the problem needs: impacts of q1 at 0.
std::shared_ptr<const PeriodicImpactingReference> AnyReference(std::shared_ptr<const MechanicalModel> model,
                                                              VectorXd q_impact, VectorXd v_pre, double period) {
  PeriodicReferenceOptions o;
  o.q_impact = std::move(q_impact);
  o.v_pre = std::move(v_pre);
  o.period = period;
  return std::make_shared<PeriodicImpactingReference>(model, o);
}

TEST(MechanicalSimulator, TwoUncoupledMassesOneBouncingMatchTheirClosedForms) {
  // Mass 1 falls under G = 10 onto the stop q1 = 0 (ε = 0.5); mass 2 oscillates on a spring
  // (k/m = 4) and never touches anything.
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 1.0, 0.0, 0.0, 2.0).finished();
  lp.K = (MatrixXd(2, 2) << 0.0, 0.0, 0.0, 8.0).finished();
  lp.force = (VectorXd(2) << -10.0, 0.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  MechanicalProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(2), (VectorXd(2) << -5.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double, const VectorXd& q, const VectorXd&) {
    return VectorXd::Zero(q.size());
  });
  p.q0 = (VectorXd(2) << 5.0, 0.3).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 3.5;
  const MechanicalResult r = MechanicalSimulator(Tight()).Simulate(p);
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  // The 1-DOF closed form: first impact at √(2h/G) = 1 s with speed 10, then flights of
  // 2 ε^k · 10 / G, accumulating at t∞ = 1 + 2 = 3 s; the zeno_height rule (1e-6 m) ends them
  // when the next flight would rise less, and the mass rests on the stop with λ = G.
  std::vector<double> expected{1.0};
  for (double speed = 5.0; expected.size() < 40; speed *= 0.5) expected.push_back(expected.back() + 2.0 * speed / 10.0);
  const std::vector<double> impacts = r.ImpactTimes(EventCopy::kPlant);
  ASSERT_GE(impacts.size(), 10u);
  for (std::size_t k = 0; k < impacts.size(); ++k) EXPECT_NEAR(impacts[k], expected[k], 1e-8) << k;
  double stick = -1.0;
  for (const MechanicalEvent& e : r.events) {
    if (e.kind == EventKind::kStick) stick = e.t;
  }
  EXPECT_NEAR(stick, 3.0, 1e-3);
  EXPECT_GE(stick, impacts.back());
  EXPECT_NEAR(r.samples.back().x_q(0), 0.0, 1e-10);
  EXPECT_NEAR(r.samples.back().lambda, 10.0, 1e-8);
  for (const MechanicalSample& s : r.samples) {
    EXPECT_NEAR(s.x_q(1), 0.3 * std::cos(2.0 * s.t), 1e-8) << s.t;  // untouched by the impacts
  }
}

TEST(MechanicalSimulator, SlidesFrictionlesslyAlongTheConstraintAndLiftsOffOnTime) {
  // A point mass in the plane resting on the floor y >= 0, pushed along it by a constant force
  // Fx = 2 and lifted by u_y = 3 t against G = 10: contact holds while λ = G − 3t > 0, so it
  // lifts off at t = 10/3, having slid x = v0 t + t² (m = 1).
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(2, 2);
  lp.force = (VectorXd(2) << 2.0, -10.0).finished();
  lp.w = (VectorXd(2) << 0.0, 1.0).finished();
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  MechanicalProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(2), (VectorXd(2) << 0.0, -5.0).finished(), 0.5);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double t, const VectorXd&, const VectorXd&) {
    return (VectorXd(2) << 0.0, 3.0 * t).finished();
  });
  p.q0 = VectorXd::Zero(2);
  p.v0 = (VectorXd(2) << 1.5, 0.0).finished();
  p.t_end = 4.0;
  const MechanicalResult r = MechanicalSimulator(Tight()).Simulate(p);
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.front().kind, EventKind::kStick);
  double lift_off = -1.0;
  for (const MechanicalEvent& e : r.events) {
    if (e.kind == EventKind::kLiftOff) lift_off = e.t;
  }
  EXPECT_NEAR(lift_off, 10.0 / 3.0, 1e-8);
  for (const MechanicalSample& s : r.samples) {
    if (s.t > lift_off) break;
    EXPECT_NEAR(s.x_q(0), 1.5 * s.t + s.t * s.t, 1e-8) << s.t;
    EXPECT_NEAR(s.x_q(1), 0.0, 1e-10) << s.t;
    EXPECT_NEAR(s.lambda, 10.0 - 3.0 * s.t, 1e-8) << s.t;
  }
  EXPECT_LT(r.contact_gap_drift, 1e-10);
  EXPECT_LT(r.contact_velocity_drift, 1e-9);
}

TEST(MechanicalSimulator, ComputedTorquePdConvergesOnTheArmsGeneratedReference) {
  auto arm = std::make_shared<PlanarArm>();
  PeriodicReferenceOptions o;
  o.q_impact = (VectorXd(2) << 0.6, -1.2).finished();
  o.v_pre = (VectorXd(2) << -2.0, 0.0).finished();
  o.period = 0.5;
  MechanicalProblem p;
  p.model = arm;
  p.reference = std::make_shared<PeriodicImpactingReference>(arm, o);
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  p.q0 = (VectorXd(2) << 0.62, -1.21).finished();
  p.v0 = p.reference->v_post();
  p.t_end = 4.8;  // between impacts: at 5.0 = 10 T the horizon would cut a pair in two
  for (ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    p.reference_source = source;
    const MechanicalResult r = MechanicalSimulator(Tight()).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    const std::vector<double> ref = r.ImpactTimes(EventCopy::kReference), plant = r.ImpactTimes(EventCopy::kPlant);
    ASSERT_GE(ref.size(), 9u);
    ASSERT_GE(plant.size(), 9u);
    // The impact times converge: the last plant impact within 1e-6 s of the reference's.
    double nearest = 1e9;
    for (double t : ref) nearest = std::min(nearest, std::fabs(t - plant.back()));
    EXPECT_LT(nearest, 1e-6);
    // Away from the impacts the plant is on the reference.
    const MechanicalSample& end = r.samples.back();
    EXPECT_LT((end.x_q - end.r_q).norm(), 1e-6);
  }
}

// The arm pushed onto the floor by a joint PD with gravity compensation towards a target below
// the floor that moves along it: it bounces, its impacts accumulate, it slides along the floor
// while the target moves, and lifts off when the target rises above the floor.
MechanicalResult PushedArm(IntegrationMethod method) {
  PlanarArmParameters ap;
  ap.restitution = 0.5;
  auto arm = std::make_shared<PlanarArm>(ap);
  MechanicalProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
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
  return MechanicalSimulator(o).Simulate(p);
}

TEST(MechanicalSimulator, ArmBouncesAccumulatesSlidesAndLiftsOffAlikeUnderAdamsAndBdf) {
  const MechanicalResult adams = PushedArm(IntegrationMethod::kAdams);
  const MechanicalResult bdf = PushedArm(IntegrationMethod::kBdf);
  ASSERT_TRUE(adams.ReachedEnd()) << adams.message;
  ASSERT_TRUE(bdf.ReachedEnd()) << bdf.message;
  int impacts = 0, sticks = 0, lift_offs = 0;
  for (const MechanicalEvent& e : adams.events) {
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
  for (const MechanicalSample& s : adams.samples) {
    if (!s.contact) continue;
    if (!seen) first = s.x_q(0);
    seen = true;
    last = s.x_q(0);
    EXPECT_NEAR(s.gap, 0.0, 1e-9);
    EXPECT_GE(s.lambda, -1e-9);
  }
  EXPECT_TRUE(seen);
  EXPECT_GT(std::fabs(last - first), 0.05);
  ASSERT_EQ(adams.events.size(), bdf.events.size());
  for (std::size_t k = 0; k < adams.events.size(); ++k) {
    EXPECT_EQ(adams.events[k].kind, bdf.events[k].kind) << k;
    EXPECT_NEAR(adams.events[k].t, bdf.events[k].t, 1e-8) << k;
  }
}

TEST(MechanicalSimulator, RefusesBadInputBeforeRunning) {
  auto arm = std::make_shared<PlanarArm>();
  MechanicalProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  p.q0 = (VectorXd(2) << -0.3, 0.0).finished();  // the tip below the floor
  p.v0 = VectorXd::Zero(2);
  try {
    MechanicalSimulator().Simulate(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q0 = [-0.3, 0]. Violated constraint: outside the constraint"), std::string::npos) << e.what();
  }
  p.q0 = VectorXd::Zero(3);
  EXPECT_THROW(MechanicalSimulator().Simulate(p), std::invalid_argument);
  SimulatorOptions affine;
  affine.method = IntegrationMethod::kAffine;
  EXPECT_THROW(MechanicalSimulator{affine}, std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
