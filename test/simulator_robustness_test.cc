// The n-DOF simulator's sampled data (the exact zero-order-hold recursion with delay and
// saturation, seeded noise), a model that fails mid-run, and events within one step: a gap or a
// contact force that dips below zero and back between two steps.

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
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

// The sampled PD with a zero-order hold on two free masses (M = diag(1, 2), no force, the
// constraint 100 m away): between updates v̇ = M⁻¹u_k is constant, so the exact solution is
// the recursion q ← q + v τ + ½M⁻¹u τ², v ← v + M⁻¹u τ over the pieces [t_k, t_k + d) (the
// previous input, 0 before the first update) and [t_k + d, t_{k+1}) (u_k = sat(−K_p q_k −
// K_d v_k))). The simulator's rows at the sample times, its requested maximum and its saturated
// fraction must equal the recursion's.
TEST(Simulator, SampledDelayedSaturatedPdEqualsTheExactZeroOrderHoldRecursion) {
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 1.0, 0.0, 0.0, 2.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.c = -100.0;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  const double kp = 4.0, kd = 2.0;
  struct Case {
    double h, d, u_max;
  };
  for (const Case& c : {Case{0.05, 0.0, 0.0}, Case{0.05, 0.02, 0.0}, Case{0.1, 0.1, 0.0}, Case{0.05, 0.01, 1.5}}) {
    SCOPED_TRACE("h = " + std::to_string(c.h) + ", d = " + std::to_string(c.d) + ", u_max = " + std::to_string(c.u_max));
    HybridProblem p;
    p.model = model;
    p.reference = AnyReference(model, (VectorXd(2) << -100.0, 0.0).finished(), (VectorXd(2) << -1.0, 0.0).finished(), 1.0);
    p.law = std::make_shared<PlantLaw>([&](const MechanicalModel&, double, const VectorXd& q, const VectorXd& v) {
      return VectorXd(-kp * q - kd * v);
    });
    p.q0 = (VectorXd(2) << 1.0, -0.5).finished();
    p.v0 = (VectorXd(2) << 0.0, 1.0).finished();
    p.t_end = 3.0;
    p.implementation.sample_period = c.h;
    p.implementation.delay = c.d;
    if (c.u_max > 0.0) p.implementation.u_max = VectorXd::Constant(2, c.u_max);
    SimulatorOptions o = Tight();
    o.output_dt = c.h;
    const SimulationResult r = Simulator(o).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;

    const VectorXd m_inv = lp.M.diagonal().cwiseInverse();
    VectorXd q = p.q0, v = p.v0, held = VectorXd::Zero(2);
    auto advance = [&](double tau, const VectorXd& u) {
      const VectorXd a = m_inv.cwiseProduct(u);
      q += v * tau + 0.5 * a * tau * tau;
      v += a * tau;
    };
    double requested = 0.0, saturated = 0.0;
    bool held_saturated = false;
    std::vector<VectorXd> exact_q;  // at t_k, k = 0, 1, ...
    const int samples = static_cast<int>(std::lround(p.t_end / c.h));
    for (int k = 0; k < samples; ++k) {
      exact_q.push_back(q);
      const VectorXd raw = -kp * q - kd * v;
      requested = std::max(requested, raw.lpNorm<Eigen::Infinity>());
      const VectorXd u = c.u_max > 0.0 ? VectorXd(raw.cwiseMax(-c.u_max).cwiseMin(c.u_max)) : raw;
      const bool sat = u != raw;
      if (c.d > 0.0) {
        advance(std::min(c.d, c.h), held);
        if (held_saturated) saturated += std::min(c.d, c.h);
      }
      held = u;
      held_saturated = sat;
      if (c.h - c.d > 0.0) {
        advance(c.h - c.d, held);
        if (held_saturated) saturated += c.h - c.d;
      }
    }
    exact_q.push_back(q);
    int compared = 0;
    for (const ArcSample& s : r.arc.samples) {
      const double k = s.t / c.h;
      if (std::abs(k - std::round(k)) > 1e-9) continue;
      const VectorXd& e = exact_q[static_cast<std::size_t>(std::lround(k))];
      EXPECT_LT((s.q - e).lpNorm<Eigen::Infinity>(), 1e-8) << "t = " << s.t;
      ++compared;
    }
    EXPECT_GE(compared, samples);
    EXPECT_NEAR(r.u_requested_max, requested, 1e-8);
    EXPECT_NEAR(r.saturated_fraction, saturated / p.t_end, 1e-9);
    if (c.u_max > 0.0) {
      EXPECT_GT(r.saturated_fraction, 0.05);
    }
  }
}

// Noise on the sampled state: the same seed gives the same run, another seed another, and σ = 0
// the noiseless run.
TEST(Simulator, NoiseOnTheSampledStateIsSeeded) {
  auto arm = std::make_shared<PlanarArm>();
  HybridProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  VectorXd rq, rv;
  p.reference->Evaluate(0.0, &rq, &rv);
  p.q0 = rq + (VectorXd(2) << 0.02, 0.01).finished();
  p.v0 = rv;
  p.t_end = 1.2;
  p.implementation.sample_period = 0.005;
  auto last_q = [&](double sigma, std::uint64_t seed) {
    p.implementation.noise_std = VectorXd::Constant(4, sigma);
    p.implementation.seed = seed;
    const SimulationResult r = Simulator(Tight()).Simulate(p);
    EXPECT_TRUE(r.ReachedEnd()) << r.message;
    return VectorXd(r.arc.samples.back().q);
  };
  const VectorXd clean = last_q(0.0, 1), a = last_q(1e-3, 1), b = last_q(1e-3, 1), c = last_q(1e-3, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a, clean);
  EXPECT_LT((a - clean).norm(), 0.05);  // small noise, small effect
}

// A law (or model) that throws mid-run ends the run with model_failure at the last accepted
// step; CVODE's fixed-point iteration would otherwise creep towards the failure for ever.
TEST(Simulator, AModelThatThrowsMidRunEndsItWithModelFailure) {
  auto arm = std::make_shared<PlanarArm>();
  HybridProblem p;
  p.model = arm;
  p.reference = AnyReference(arm, (VectorXd(2) << 0.6, -1.2).finished(), (VectorXd(2) << -2.0, 0.0).finished(), 0.5);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double t, const VectorXd& q, const VectorXd&) -> VectorXd {
    if (t > 1.0) throw std::runtime_error("the law's table ends at t = 1");
    return VectorXd::Zero(q.size());
  });
  p.q0 = (VectorXd(2) << 1.2, -0.4).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 3.0;
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kBdf}) {
    const SimulationResult r = Simulator(Tight(m)).Simulate(p);
    EXPECT_EQ(r.status, SimulationStatus::kModelFailure) << ToString(m);
    EXPECT_NE(r.message.find("the law's table ends at t = 1"), std::string::npos) << r.message;
    EXPECT_GT(r.end_time, 0.99);
    EXPECT_LE(r.end_time, 1.0);
    EXPECT_LT(r.stats.steps, 10000);
    EXPECT_DOUBLE_EQ(r.arc.samples.back().t, r.end_time);  // the rows up to there are kept
  }
}

// A dip below the constraint that lasts less than one step of CVODE: free flight under a constant
// upward force a = 1 along the parabola q(t) = ½ a (t − 2)² − 1e-4, which is below 0 only for
// |t − 2| < √(2e-4) = 0.0141 s, long after Adams' steps have grown past that (the motion is a
// polynomial it integrates exactly). The step-end sign check of g_N cannot see it; the watched
// normal velocity γ (a root where the gap has a minimum) does: the impact is at 2 − √(2e-4).
TEST(Simulator, ADipShorterThanAStepIsAnImpact) {
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(1, 1);
  lp.force = VectorXd::Constant(1, 1.0);
  lp.w = VectorXd::Constant(1, 1.0);
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  HybridProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(1), VectorXd::Constant(1, -1.0), 10.0);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double, const VectorXd& q, const VectorXd&) {
    return VectorXd::Zero(q.size());
  });
  p.q0 = VectorXd::Constant(1, 2.0 - 1e-4);
  p.v0 = VectorXd::Constant(1, -2.0);
  p.t_end = 3.0;
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kBdf}) {
    SimulatorOptions o = Tight(m);
    o.output_dt = 0.0;
    const SimulationResult r = Simulator(o).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    const std::vector<double> impacts = r.arc.PlantImpactTimes();
    ASSERT_EQ(impacts.size(), 1u) << ToString(m) << ": the dip was stepped over (" << r.stats.steps << " steps)";
    // Located on the step's dense output: its error in g_N (~1e-11 here) over the crossing speed
    // 0.014 m/s (1.5e-9 s measured with Adams, 6e-9 with BDF).
    EXPECT_NEAR(impacts[0], 2.0 - std::sqrt(2e-4), 5e-8) << ToString(m);
    for (const ArcSample& s : r.arc.samples) EXPECT_GE(s.gap, -1e-9) << ToString(m) << " t = " << s.t;
  }
}

// A contact force that dips below zero for less than a step: a mass at rest on the floor under
// G = 10, lifted by u(t) = 12 − 10⁴ (t − 2)², which outweighs G only for |t − 2| < √(2·10⁻⁴) =
// 0.0141 s. At rest the state does not change, so CVODE's steps grow far past that (3 steps over
// 3 s) and λ = G − u is positive at both ends of the step; its watched rate λ̇ = 2·10⁴ (t − 2)
// rises through 0 at the minimum, where λ < 0: the lift-off is at the first zero, 2 − √(2·10⁻⁴).
// (An input pulse that leaves λ̇ at 0 on both sides of a step, u constant outside it, is not
// seen by any step-end check: bound the step with solver.max_step for such inputs.)
TEST(Simulator, AContactForceDipShorterThanAStepIsALiftOff) {
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(1, 1);
  lp.force = VectorXd::Constant(1, -10.0);
  lp.w = VectorXd::Constant(1, 1.0);
  lp.restitution = 0.5;
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  HybridProblem p;
  p.model = model;
  p.reference = AnyReference(model, VectorXd::Zero(1), VectorXd::Constant(1, -15.0), 3.0);
  p.law = std::make_shared<PlantLaw>([](const MechanicalModel&, double t, const VectorXd&, const VectorXd&) {
    return VectorXd::Constant(1, 12.0 - 1e4 * (t - 2.0) * (t - 2.0));
  });
  p.q0 = VectorXd::Zero(1);
  p.v0 = VectorXd::Zero(1);
  p.t_end = 3.0;
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kBdf}) {
    SimulatorOptions o = Tight(m);
    o.output_dt = 0.0;
    const SimulationResult r = Simulator(o).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    double lift_off = -1.0;
    for (const HybridEvent& e : r.arc.events) {
      if (e.kind == EventKind::kLiftOff && lift_off < 0.0) lift_off = e.t;
    }
    ASSERT_GT(lift_off, 0.0) << ToString(m) << ": the pulse was stepped over (" << r.stats.steps << " steps)";
    EXPECT_NEAR(lift_off, 2.0 - std::sqrt(2e-4), 1e-7) << ToString(m);
  }
}

}  // namespace
}  // namespace hytrack
