// Law (12) and the mirror law in n DOF against the theory: the
// linearised impact map is the impact law of a `linear` model; the tracked error is continuous
// across jumps and V never rises across them (exactly constant for the mirror law with ε = 1);
// between events the error obeys the linear error dynamics; along runs on a coupled two-mass
// model V never rises beyond solver noise and d_ε converges, under Adams and the exact flow.

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/theorem_two_conditions.h"
#include "hytrack/controllers/tracking_error_measure.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Two masses coupled by springs and by a non-diagonal M, the constraint q1 + 0.3 q2 ≥ 0: the
// impact map mixes both coordinates.
std::shared_ptr<const LinearMechanicalModel> CoupledModel(double restitution) {
  LinearMechanicalParameters lp;
  lp.M = (MatrixXd(2, 2) << 2.0, 0.5, 0.5, 1.0).finished();
  lp.K = (MatrixXd(2, 2) << 20.0, -5.0, -5.0, 10.0).finished();
  lp.C = (MatrixXd(2, 2) << 0.1, 0.0, 0.0, 0.1).finished();
  lp.force = (VectorXd(2) << -10.0, -5.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.3).finished();
  lp.restitution = restitution;
  return std::make_shared<LinearMechanicalModel>(lp);
}

const VectorXd kImpact = (VectorXd(2) << -0.06, 0.2).finished();  // w·q* = 0

DissipativeTrackingLaw Law(const MechanicalModel& model, double law_restitution, double kp = 100.0, double kd = 20.0) {
  const ImpactLinearization impact = ImpactLinearization::At(model, kImpact);
  const Eigen::Matrix2d p2 = SynthesizeLyapunovMatrix(kp, kd, Eigen::Matrix2d::Identity());
  return DissipativeTrackingLaw(kp * MatrixXd::Identity(2, 2), kd * MatrixXd::Identity(2, 2),
                                DissipativeTrackingLaw::KroneckerP(p2, impact.m_star), law_restitution, impact);
}

// The largest relative rises of the law's own V (of the mode each row is in) along the arc:
// between consecutive rows of one flow interval and across each jump (pre- to post-jump row),
// where V ≥ 1e-6 V(t0): below that (|e| ≲ 1e-3 |e(t0)|) the integration error and the located
// impact's constraint error (δ ≈ 1e-12, moving V by about δ/|e| relative) exceed 1e-9, and a
// "rise" there is the solver's noise.
struct Rises {
  double flow = -1.0, jump = -1.0;
};
Rises LawLyapunovRises(const SimulationResult& r, const DissipativeTrackingLaw& law, const MechanicalModel& model) {
  const ImpactHistory history;
  std::vector<double> v(r.arc.samples.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    const ArcSample& s = r.arc.samples[k];
    MatrixXd M;
    VectorXd h;
    model.CalcMassMatrix(s.q, &M);
    model.CalcBiasTerm(s.t, s.q, s.v, &h);
    const VectorXd ra = VectorXd::Zero(s.q.size());
    v[k] = law.Lyapunov(LawInput(s.t, s.r_q, s.r_v, ra, s.q, s.v, M, h, model, history), s.mode);
  }
  Rises rises;
  const double floor = 1e-6 * v.front();
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    const ArcSample &a = r.arc.samples[k], &b = r.arc.samples[k + 1];
    if (v[k] < floor) continue;
    const double rise = (v[k + 1] - v[k]) / v[k];
    if (a.kind == SampleKind::kPreJump && b.kind == SampleKind::kPostJump) {
      rises.jump = std::max(rises.jump, rise);
    } else if (a.j_r == b.j_r && a.j_x == b.j_x && a.mode == b.mode) {
      rises.flow = std::max(rises.flow, rise);
    }
  }
  return rises;
}

// A random state on the constraint moving into it (a state just before an impact).
void OnTheConstraint(std::mt19937& rng, VectorXd* q, VectorXd* v) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  *q = kImpact + VectorXd::Constant(2, 0.0);
  (*q)(1) += u(rng);
  (*q)(0) = -0.3 * (*q)(1);  // back onto w·q = 0
  *v = (VectorXd(2) << u(rng), u(rng)).finished();
  const double gamma = (*v)(0) + 0.3 * (*v)(1);
  if (gamma >= 0.0) (*v)(0) -= gamma + 0.5;  // into the constraint
}

TEST(ImpactLinearization, IsTheImpactLawOfALinearModelAndItsInverse) {
  const auto model = CoupledModel(0.6);
  const ImpactLinearization g = ImpactLinearization::At(*model, kImpact);
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    VectorXd q, v;
    OnTheConstraint(rng, &q, &v);
    const ImpactOutcome out = ApplyImpactLaw(*model, q, v, 0.6);
    const VectorXd mapped = g.Map(0.6, q, v);
    EXPECT_LT((mapped.head(2) - q).norm(), 1e-14);  // positions on the constraint are kept
    EXPECT_LT((mapped.tail(2) - out.v_post).norm(), 1e-13 * (1.0 + v.norm()));
    const VectorXd back = g.Map(1.0 / 0.6, mapped.head(2), mapped.tail(2));
    EXPECT_LT((back.tail(2) - v).norm(), 1e-13 * (1.0 + v.norm()));
  }
  // Off the constraint the normal gap is scaled by −ε: g_N(G q) = −ε g_N(q).
  const VectorXd q = (VectorXd(2) << 0.3, -0.1).finished();
  const VectorXd mapped = g.Map(0.6, q, VectorXd::Zero(2));
  EXPECT_NEAR(model->CalcGap(mapped.head(2)), -0.6 * model->CalcGap(q), 1e-15);
}

// Theorem 2's jump conditions at random states on the constraint: at a reference impact in mode
// a the error tracked is continuous (V_b⁺ = V_a⁻); at a plant impact in mode a, V_c⁺ = V_a⁻;
// after the second impact (plant in mode b, reference in mode c) V_a⁺ ≤ V⁻, with equality for
// ε = 1 (the mirror law's property [11]).
TEST(DissipativeTrackingLaw, VIsContinuousAcrossFirstImpactsAndDoesNotRiseAcrossSecondOnes) {
  for (const double eps : {0.6, 1.0}) {
    SCOPED_TRACE("eps = " + std::to_string(eps));
    const auto model = CoupledModel(eps);
    const DissipativeTrackingLaw law = Law(*model, eps);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst_equality = 0.0;
    for (int k = 0; k < 200; ++k) {
      VectorXd rq, rv, xq, xv;
      OnTheConstraint(rng, &rq, &rv);
      xq = rq + 0.2 * VectorXd::Random(2).cwiseAbs();  // above the constraint
      xv = rv + VectorXd::Random(2);
      const VectorXd rv_post = ApplyImpactLaw(*model, rq, rv, eps).v_post;
      // The reference jumps, the plant is in flight: V_b after equals V_a before.
      const double va = law.LyapunovFunctions(rq, rv, xq, xv)(0);
      const double vb_post = law.LyapunovFunctions(rq, rv_post, xq, xv)(1);
      worst_equality = std::max(worst_equality, std::abs(vb_post - va) / va);
      // The plant jumps (x on the constraint), the reference is in flight: V_c after equals V_a.
      VectorXd pq, pv;
      OnTheConstraint(rng, &pq, &pv);
      const VectorXd fq = pq + 0.2 * VectorXd::Random(2).cwiseAbs(), fv = pv + VectorXd::Random(2);
      const VectorXd pv_post = ApplyImpactLaw(*model, pq, pv, eps).v_post;
      const double va_plant = law.LyapunovFunctions(fq, fv, pq, pv)(0);
      const double vc_post = law.LyapunovFunctions(fq, fv, pq, pv_post)(2);
      worst_equality = std::max(worst_equality, std::abs(vc_post - va_plant) / va_plant);
      // Second impacts: the plant jumps while the reference has (mode b → a), and the reference
      // jumps while the plant has (mode c → a).
      const double vb = law.LyapunovFunctions(rq, rv_post, pq, pv)(1);
      const double va_after_plant = law.LyapunovFunctions(rq, rv_post, pq, pv_post)(0);
      const double vc = law.LyapunovFunctions(rq, rv, pq, pv_post)(2);
      const double va_after_reference = law.LyapunovFunctions(rq, rv_post, pq, pv_post)(0);
      if (eps == 1.0) {
        EXPECT_NEAR(va_after_plant, vb, 1e-12 * vb) << k;
        EXPECT_NEAR(va_after_reference, vc, 1e-12 * vc) << k;
      } else {
        EXPECT_LE(va_after_plant, vb * (1.0 + 1e-12)) << k;
        EXPECT_LE(va_after_reference, vc * (1.0 + 1e-12)) << k;
      }
    }
    EXPECT_LT(worst_equality, 1e-12);
  }
}

// Between events the tracked error of each mode obeys ë + K_d ė + K_p e = 0: the law's input
// gives the plant exactly the acceleration of the target minus the feedback.
TEST(DissipativeTrackingLaw, EachModesErrorObeysTheLinearErrorDynamics) {
  const auto model = CoupledModel(0.6);
  const DissipativeTrackingLaw law = Law(*model, 0.6, 30.0, 11.0);
  std::mt19937 rng(3);
  for (int mode = 0; mode < 3; ++mode) {
    const VectorXd rq = VectorXd::Random(2), rv = VectorXd::Random(2), ra = VectorXd::Random(2);
    const VectorXd q = VectorXd::Random(2), v = VectorXd::Random(2);
    MatrixXd M;
    VectorXd h;
    model->CalcMassMatrix(q, &M);
    model->CalcBiasTerm(0.0, q, v, &h);
    const ImpactHistory history;
    VectorXd u(2);
    law.Control(LawInput(0.0, rq, rv, ra, q, v, M, h, *model, history), mode, u);
    const VectorXd xa = M.llt().solve(u - h);  // M q̈ + h = u (B = I)
    VectorXd tq, tv, ta;
    law.Target(mode, rq, rv, ra, &tq, &tv, &ta);
    const VectorXd residual = (xa - ta) + 11.0 * (v - tv) + 30.0 * (q - tq);
    EXPECT_LT(residual.norm(), 1e-12) << mode;
  }
}

// Law (12) on the coupled model, from 5 initial states near the reference, under Adams and the
// exact flow: V never rises beyond solver noise in flow or across jumps, and d_ε converges.
TEST(DissipativeTrackingLaw, LawTwelveNeverRaisesVAndConvergesOnACoupledLinearModel) {
  const auto model = CoupledModel(0.6);
  PeriodicReferenceOptions ro;
  ro.q_impact = kImpact;
  ro.v_pre = (VectorXd(2) << -1.5, 0.2).finished();
  ro.period = 0.6;
  auto reference = std::make_shared<PeriodicImpactingReference>(model, ro);
  const TrackingErrorMeasure distance(model, kImpact, 0.6);
  const std::vector<std::pair<VectorXd, VectorXd>> starts = {
      {(VectorXd(2) << 0.05, 0.25).finished(), (VectorXd(2) << 0.9, 0.0).finished()},
      {(VectorXd(2) << 0.0, 0.2).finished(), (VectorXd(2) << 2.0, -0.3).finished()},
      {(VectorXd(2) << 0.1, 0.1).finished(), (VectorXd(2) << 0.0, 0.5).finished()},
      {(VectorXd(2) << -0.02, 0.3).finished(), (VectorXd(2) << 1.5, 0.2).finished()},
      {(VectorXd(2) << 0.2, 0.15).finished(), (VectorXd(2) << -0.5, 0.0).finished()},
  };
  for (IntegrationMethod method : {IntegrationMethod::kAdams, IntegrationMethod::kAffine}) {
    for (std::size_t k = 0; k < starts.size(); ++k) {
      SCOPED_TRACE(ToString(method) + ", start " + std::to_string(k));
      HybridProblem p;
      p.model = model;
      p.reference = reference;
      p.reference_source = ReferenceSource::kClosedForm;
      p.law = std::make_shared<DissipativeTrackingLaw>(Law(*model, 0.6));
      p.q0 = starts[k].first;
      p.v0 = starts[k].second;
      p.t_end = 4.8;
      SimulatorOptions o;
      o.method = method;
      o.rtol = o.atol = 1e-10;
      o.output_dt = 0.01;
      const SimulationResult r = Simulator(o).Simulate(p);
      ASSERT_TRUE(r.ReachedEnd()) << r.message;
      EXPECT_GE(r.arc.PlantImpactTimes().size(), 6u);
      // Modes b and c are used: entered at the first of two impacts, left at the second.
      long mode_changes = r.arc.Count(EventKind::kModeSwitch);
      for (const HybridEvent& e : r.arc.events) mode_changes += e.kind == EventKind::kImpact && e.mode_after != e.mode_before;
      EXPECT_GE(mode_changes, 6);
      // V of the law's mode never rises (measured: ≤ 3e-15), nor Theorem 2's V with its P.
      const Rises rises = LawLyapunovRises(r, *std::static_pointer_cast<const DissipativeTrackingLaw>(p.law), *model);
      EXPECT_LE(rises.flow, 1e-9);
      EXPECT_LE(rises.jump, 1e-9);
      TrackingEvaluationOptions above_noise;
      above_noise.lyapunov_floor = 1e-6;
      const TrackingEvaluation e =
          EvaluateTracking(r, TrackingYardstick::For(model, kImpact, Law(*model, 0.6).P()), above_noise);
      EXPECT_LE(e.lyapunov_max_rise_flow, 1e-9);
      EXPECT_LE(e.lyapunov_max_rise_jump, 1e-9);
      const ArcSample& first = r.arc.samples.front();
      const ArcSample& last = r.arc.samples.back();
      const double d0 = distance.Distance(first.r_q, first.r_v, first.q, first.v);
      const double d1 = distance.Distance(last.r_q, last.r_v, last.q, last.v);
      EXPECT_LT(d1, 1e-3 * std::max(1.0, d0)) << d0 << " -> " << d1;
    }
  }
}

// The same on the arm (configuration-dependent M and W, the impact map linearised at the
// reference's impact configuration q*, where Theorem 2 is not proven): from 5 initial states
// near the reference V is observed never to rise beyond solver noise, and d_ε converges.
TEST(DissipativeTrackingLaw, LawTwelveIsObservedNeverToRaiseVOnTheArm) {
  auto arm = std::make_shared<PlanarArm>(PlanarArmParameters());
  const VectorXd q_star = (VectorXd(2) << 0.6, -1.2).finished();
  PeriodicReferenceOptions ro;
  ro.q_impact = q_star;
  ro.v_pre = (VectorXd(2) << -2.0, 0.0).finished();
  ro.period = 0.5;
  auto reference = std::make_shared<PeriodicImpactingReference>(arm, ro);
  const ImpactLinearization at = ImpactLinearization::At(*arm, q_star);
  const MatrixXd kp = 100.0 * MatrixXd::Identity(2, 2), kd = 20.0 * MatrixXd::Identity(2, 2);
  auto law = std::make_shared<DissipativeTrackingLaw>(kp, kd, SynthesizeLyapunovMatrix(kp, kd, at.m_star, Eigen::Matrix2d::Identity()), arm->restitution(), at);
  const TrackingErrorMeasure distance(arm, q_star, arm->restitution());
  const std::vector<std::pair<VectorXd, VectorXd>> starts = {
      {(VectorXd(2) << 0.62, -1.21).finished(), VectorXd::Zero(2)},
      {(VectorXd(2) << 0.65, -1.2).finished(), (VectorXd(2) << 0.5, 0.0).finished()},
      {(VectorXd(2) << 0.6, -1.15).finished(), (VectorXd(2) << 0.0, 0.4).finished()},
      {(VectorXd(2) << 0.7, -1.3).finished(), (VectorXd(2) << -0.3, 0.3).finished()},
      {(VectorXd(2) << 0.58, -1.1).finished(), (VectorXd(2) << 0.2, -0.2).finished()},
  };
  for (std::size_t k = 0; k < starts.size(); ++k) {
    SCOPED_TRACE("start " + std::to_string(k));
    HybridProblem p;
    p.model = arm;
    p.reference = reference;
    p.reference_source = ReferenceSource::kClosedForm;
    p.law = law;
    p.q0 = starts[k].first;
    p.v0 = starts[k].second;
    ASSERT_GE(arm->CalcGap(p.q0), 0.0);
    p.t_end = 4.8;
    SimulatorOptions o;
    o.rtol = o.atol = 1e-10;
    o.output_dt = 0.01;
    const SimulationResult r = Simulator(o).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    const Rises rises = LawLyapunovRises(r, *law, *arm);
    EXPECT_LE(rises.flow, 1e-9);
    EXPECT_LE(rises.jump, 1e-9);
    const ArcSample& first = r.arc.samples.front();
    const ArcSample& last = r.arc.samples.back();
    const double d0 = distance.Distance(first.r_q, first.r_v, first.q, first.v);
    const double d1 = distance.Distance(last.r_q, last.r_v, last.q, last.v);
    EXPECT_LT(d1, 1e-3 * std::max(1.0, d0)) << d0 << " -> " << d1;
  }
}

// Theorem 2's conditions in n DOF: for scalar gains and P = P₂ ⊗ M* every one holds on the
// coupled linear model, the sampled jumps to rounding. With matrix gains the synthesised P
// satisfies the flow LMI, and whether V can rise at a second impact is for the check to say.
// On the arm the linearised map is exact only at q*: the sampled jumps away from it show the
// rise that Theorem 2 does not cover.
TEST(TheoremTwoModels, HoldsForScalarGainsAndReportsWhatMatrixGainsAndTheArmBreak) {
  const auto model = CoupledModel(0.6);
  const DissipativeTrackingLaw law = Law(*model, 0.6);
  const TheoremTwoReport ok = CheckTheoremTwo(law, *model);
  EXPECT_TRUE(ok.Holds()) << ok.Describe();
  EXPECT_LT(ok.sampled_jump_rise, 1e-12) << ok.Describe();
  EXPECT_NEAR(ok.jump_max_ratio, 1.0, 1e-12);  // tangential motion is kept: equality there

  const ImpactLinearization impact = ImpactLinearization::At(*model, kImpact);
  const MatrixXd kp = (MatrixXd(2, 2) << 100.0, 30.0, 0.0, 40.0).finished();
  const MatrixXd kd = (MatrixXd(2, 2) << 20.0, 0.0, 5.0, 12.0).finished();
  const MatrixXd P = SynthesizeLyapunovMatrix(kp, kd, impact.m_star, Eigen::Matrix2d::Identity());
  const DissipativeTrackingLaw matrix(kp, kd, P, 0.6, impact);
  const TheoremTwoReport m = CheckTheoremTwo(matrix, *model);
  EXPECT_GT(m.p_min_eigenvalue, 0.0);
  EXPECT_LT(m.flow_max_eigenvalue, 0.0);
  // The sampled jumps agree with the linear-algebra bound: a rise is possible exactly when
  // λ_max(P⁻¹ĜᵀPĜ) > 1.
  EXPECT_EQ(m.jump_max_ratio > 1.0 + 1e-12, m.sampled_jump_rise > 1e-9) << m.Describe();

  PlanarArmParameters arm_parameters;
  auto arm = std::make_shared<PlanarArm>(arm_parameters);
  const VectorXd q_star = (VectorXd(2) << 0.6, -1.2).finished();
  const ImpactLinearization at = ImpactLinearization::At(*arm, q_star);
  const DissipativeTrackingLaw on_arm(100.0 * MatrixXd::Identity(2, 2), 20.0 * MatrixXd::Identity(2, 2),
                                      SynthesizeLyapunovMatrix(100.0 * MatrixXd::Identity(2, 2),
                                                            20.0 * MatrixXd::Identity(2, 2), at.m_star, Eigen::Matrix2d::Identity()),
                                      arm->restitution(), at);
  const TheoremTwoReport a = CheckTheoremTwo(on_arm, *arm);
  EXPECT_LT(a.flow_max_eigenvalue, 0.0);
  EXPECT_LE(a.jump_max_ratio, 1.0 + 1e-12);
  EXPECT_GT(a.sampled_jump_rise, 1e-9) << a.Describe();  // not covered by Theorem 2 away from q*
}

// The three-way check of the 1-DOF sweeps on n-DOF sliding motions: bouncing-mass.yaml (n = 1,
// the paper's weak gains) over 6 × 6 initial states, every law, under CVODE Adams, Adams with
// max_step = 0.002 and the exact flow: every row has the same status, convergence, impact
// counts, contacts and number of sliding motions, and some runs slide.
TEST(DissipativeTrackingLaw, SweepRowsAgreeUnderAdamsMaxStepAndTheExactFlowWithSlidingMotions) {
  const std::string file = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/bouncing-mass.yaml";
  const ScenarioDocument doc = ScenarioDocument::FromFile(file);
  auto run = [&](const std::vector<SweepAxis>& extra, std::optional<IntegrationMethod> method) {
    SweepOptions o;
    o.axes = {SweepAxis::Parse("x0.q.0=0:5:6"), SweepAxis::Parse("x0.v.0=-5:15:6"), SweepAxis::Parse("t_end=28.5")};
    o.axes.insert(o.axes.end(), extra.begin(), extra.end());
    o.threads = 2;
    o.method = method;
    std::vector<SweepRow> rows;
    RunSweep(doc, o, [&](const SweepRow& r) { rows.push_back(r); });
    return rows;
  };
  const std::vector<SweepRow> adams = run({}, std::nullopt);
  const std::vector<SweepRow> max_step = run({SweepAxis::Parse("solver.max_step=0.002")}, std::nullopt);
  const std::vector<SweepRow> exact = run({}, IntegrationMethod::kAffine);
  ASSERT_EQ(adams.size(), 108u);
  long sliding = 0;
  for (const std::vector<SweepRow>* other : {&max_step, &exact}) {
    ASSERT_EQ(other->size(), adams.size());
    for (std::size_t k = 0; k < adams.size(); ++k) {
      const SweepRow &a = adams[k], &b = (*other)[k];
      SCOPED_TRACE(a.controller + " from (" + std::to_string(a.values[0]) + ", " + std::to_string(a.values[1]) + ")");
      EXPECT_EQ(a.status, b.status);
      EXPECT_EQ(a.converged, b.converged);
      EXPECT_EQ(a.plant_impact_count, b.plant_impact_count);
      EXPECT_EQ(a.reference_impact_count, b.reference_impact_count);
      EXPECT_EQ(a.missed_impacts, b.missed_impacts);
      EXPECT_EQ(a.extra_impacts, b.extra_impacts);
      EXPECT_EQ(a.contacts, b.contacts);
      EXPECT_EQ(a.sliding, b.sliding);
    }
  }
  for (const SweepRow& r : adams) sliding += r.sliding;
  EXPECT_GT(sliding, 10);
}

}  // namespace
}  // namespace hytrack
