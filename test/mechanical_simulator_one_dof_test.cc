// The n-DOF simulator for n = 1 against the 1-DOF HybridSimulator on the same plant, reference
// and law: PD, the switched laws (12) and the mirror law, and their sliding motions give the same
// impacts and the same arc. Two independent loops checking each other (issue 21).

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/controllers/dissipative_tracking_controller.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/mechanical_switching_law.h"
#include "hytrack/controllers/one_dof_tracking_law.h"
#include "hytrack/controllers/pd_controller.h"
#include "hytrack/models/expression_force.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/plant_mechanical_model.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/trajectory_mechanical_reference.h"
#include "hytrack/solver/hybrid_simulator.h"
#include "hytrack/solver/mechanical_simulator.h"
#include "hysteresis_law.h"
#include "mechanical_test_support.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::AnyReference;
using testing::Tight;

class GeneratedReference1D final : public ReferenceTrajectory {
 public:
  explicit GeneratedReference1D(std::shared_ptr<const PeriodicImpactingReference> r) : r_(std::move(r)) {}
  State Evaluate(double t, int j) const override {
    VectorXd q, v, a;
    r_->EvaluateOnFlight(t, j, &q, &v, &a);
    return State(q(0), v(0));
  }
  double ImpactTime(int j) const override { return r_->ImpactTime(j); }
  int IntervalAt(double t) const override {
    return static_cast<int>(std::floor((t - r_->options().t0) / r_->options().period));
  }
  std::string Describe() const override { return "generated"; }

 private:
  std::shared_ptr<const PeriodicImpactingReference> r_;
};

class GeneratedFeedforward1D final : public Force {
 public:
  explicit GeneratedFeedforward1D(std::shared_ptr<const PeriodicImpactingReference> r) : r_(std::move(r)) {}
  double Value(double t, double, double, int) const override { return r_->Feedforward(t)(0); }
  std::string Describe() const override { return "generated u_ff"; }

 private:
  std::shared_ptr<const PeriodicImpactingReference> r_;
};

// The 1-DOF problem on the generated reference `reference` (closed form): the plant (1) under
// gravity G with restitution ε, `controller`, from x0 to t_end.
HybridProblem OnTheGeneratedReference(const std::shared_ptr<const PeriodicImpactingReference>& reference, double G,
                                      double eps, std::shared_ptr<const TrackingController> controller, const State& x0,
                                      double t_end) {
  HybridProblem one;
  one.plant = std::make_shared<Plant>(std::make_shared<StandardForce>(StandardForce::Gravity(G)), eps);
  one.feedforward = std::make_shared<GeneratedFeedforward1D>(reference);
  one.closed_form_reference = std::make_shared<GeneratedReference1D>(reference);
  one.reference_source = ReferenceSource::kClosedForm;
  one.controller = std::move(controller);
  one.x0 = x0;
  one.t_end = t_end;
  return one;
}

// The plant (1) under gravity G as a `linear` model: M = 1, h = G, g_N = q, restitution ε.
std::shared_ptr<const LinearMechanicalModel> FallingMass(double G, double eps) {
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(1, 1);
  lp.force = VectorXd::Constant(1, -G);
  lp.w = VectorXd::Constant(1, 1.0);
  lp.restitution = eps;
  return std::make_shared<LinearMechanicalModel>(lp);
}

// The n = 1 problem of the 1-DOF problem `one`: its initial state and horizon, `model`,
// `reference` and `law`.
MechanicalProblem AsNDof(const HybridProblem& one, std::shared_ptr<const MechanicalModel> model,
                         std::shared_ptr<const MechanicalReference> reference, std::shared_ptr<const MechanicalTrackingLaw> law) {
  MechanicalProblem n;
  n.model = std::move(model);
  n.reference = std::move(reference);
  n.reference_source = one.reference_source;
  n.law = std::move(law);
  n.q0 = VectorXd::Constant(1, one.x0(0));
  n.v0 = VectorXd::Constant(1, one.x0(1));
  n.t0 = one.t0;
  n.t_end = one.t_end;
  return n;
}

// The grid rows both runs have at the same time with the same jump counters.
std::vector<std::pair<const ArcSample*, const MechanicalSample*>> MatchedRows(const SimulationResult& a,
                                                                               const MechanicalResult& b) {
  std::vector<std::pair<const ArcSample*, const MechanicalSample*>> rows;
  for (const MechanicalSample& s : b.samples) {
    for (const ArcSample& g : a.arc.samples) {
      if (g.kind != SampleKind::kGrid || std::abs(g.t - s.t) > 1e-12 || g.j_x != s.j_x || g.j_r != s.j_r) continue;
      rows.emplace_back(&g, &s);
      break;
    }
  }
  return rows;
}

// (time, mode after) of every mode change: the 1-DOF run's at switching roots or with a jump,
// the n-DOF run's mode-switch events.
std::vector<std::pair<double, int>> ModeChanges(const SimulationResult& a) {
  std::vector<std::pair<double, int>> changes;
  for (const HybridEvent& e : a.arc.events) {
    if (e.mode_after != e.mode_before) changes.emplace_back(e.t, e.mode_after);
  }
  return changes;
}
std::vector<std::pair<double, int>> ModeChanges(const MechanicalResult& b) {
  std::vector<std::pair<double, int>> changes;
  for (const MechanicalEvent& e : b.events) {
    if (e.kind == EventKind::kModeSwitch) changes.emplace_back(e.t, static_cast<int>(e.value));
  }
  return changes;
}

// The contact events (zeno, stick, lift_off) of a run: kind, time and value (t∞ for zeno and
// stick).
std::vector<std::tuple<EventKind, double, double>> ContactEvents(const SimulationResult& a) {
  std::vector<std::tuple<EventKind, double, double>> events;
  for (const HybridEvent& e : a.arc.events) {
    if (e.kind == EventKind::kZeno || e.kind == EventKind::kStick || e.kind == EventKind::kLiftOff) {
      events.emplace_back(e.kind, e.t, e.kind == EventKind::kLiftOff ? e.t : e.value);
    }
  }
  return events;
}
std::vector<std::tuple<EventKind, double, double>> ContactEvents(const MechanicalResult& b) {
  std::vector<std::tuple<EventKind, double, double>> events;
  for (const MechanicalEvent& e : b.events) {
    if (e.kind == EventKind::kZeno || e.kind == EventKind::kStick || e.kind == EventKind::kLiftOff) {
      events.emplace_back(e.kind, e.t, e.kind == EventKind::kLiftOff ? e.t : e.value);
    }
  }
  return events;
}

TEST(MechanicalSimulator, OneDofLinearModelEqualsTheOneDofSimulator) {
  const double G = 10.0, eps = 0.5;
  const auto model = FallingMass(G, eps);
  auto reference = AnyReference(model, VectorXd::Zero(1), VectorXd::Constant(1, -5.0), 1.2);
  ControllerGains gains;
  gains.kp = 4.0;
  gains.kd = 4.0;
  gains.restitution = eps;
  gains.P = SynthesizeLyapunovMatrix(gains.kp, gains.kd, 0.5 * Eigen::Matrix2d::Identity());  // PD ignores P
  const HybridProblem one = OnTheGeneratedReference(reference, G, eps, std::make_shared<PdController>(gains), State(0.4, 1.0), 7.0);
  const MechanicalProblem n = AsNDof(one, model, reference, std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(1, gains.kp, gains.kd)));
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kBdf}) {
    SCOPED_TRACE(ToString(m));
    SimulatorOptions o = Tight(m);
    o.output_dt = 0.05;
    const SimulationResult a = HybridSimulator(o).Simulate(one);
    const MechanicalResult b = MechanicalSimulator(o).Simulate(n);
    ASSERT_TRUE(a.ReachedEnd()) << a.message;
    ASSERT_TRUE(b.ReachedEnd()) << b.message;
    const std::vector<double> ta = a.arc.PlantImpactTimes(), tb = b.ImpactTimes(EventCopy::kPlant);
    const std::vector<double> ra = a.arc.ReferenceImpactTimes(), rb = b.ImpactTimes(EventCopy::kReference);
    ASSERT_GE(ta.size(), 5u);
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t k = 0; k < ta.size(); ++k) EXPECT_NEAR(ta[k], tb[k], 1e-10) << k;
    ASSERT_EQ(ra.size(), rb.size());
    for (std::size_t k = 0; k < ra.size(); ++k) EXPECT_NEAR(ra[k], rb[k], 1e-12) << k;
    // The grid rows: the plant's state and the input agree.
    const auto rows = MatchedRows(a, b);
    for (const auto& [g, s] : rows) {
      EXPECT_NEAR(g->x(0), s->x_q(0), 1e-9) << s->t;
      EXPECT_NEAR(g->x(1), s->x_v(0), 1e-9) << s->t;
      EXPECT_NEAR(g->r(0), s->r_q(0), 1e-12) << s->t;
      EXPECT_NEAR(g->u, s->u(0), 1e-8) << s->t;
    }
    EXPECT_GE(rows.size(), 100u);
  }
}

// Rows every kRowStep seconds in the runs that compare the two simulators.
constexpr double kRowStep = 0.05;

// `one` under HybridSimulator and `n` under MechanicalSimulator, both at rtol = atol = `rtol`
// with rows every kRowStep.
std::pair<SimulationResult, MechanicalResult> RunBoth(const HybridProblem& one, const MechanicalProblem& n,
                                                      double rtol = 1e-11,
                                                      IntegrationMethod method = IntegrationMethod::kAdams) {
  SimulatorOptions o = Tight();
  o.method = method;
  o.rtol = o.atol = rtol;
  o.output_dt = kRowStep;
  return {HybridSimulator(o).Simulate(one), MechanicalSimulator(o).Simulate(n)};
}

// Law (12) and the mirror law in n DOF (issue 22) for n = 1 are the 1-DOF laws: on the 1-DOF
// linear model (M = 1, gravity, w = 1) with the generated reference, MechanicalSwitchingLaw
// (P = P₂ ⊗ M* = P₂, q* = 0) and DissipativeTrackingController give the same impacts, the same
// mode switches at the same times, and the same rows.
TEST(MechanicalSimulator, OneDofSwitchingLawsEqualTheOneDofLaws) {
  const double G = 10.0, eps = 0.5;
  const auto model = FallingMass(G, eps);
  auto reference = AnyReference(model, VectorXd::Zero(1), VectorXd::Constant(1, -5.0), 1.2);
  const ImpactLinearization impact = ImpactLinearization::At(*model, VectorXd::Zero(1));
  int switches_seen = 0;
  for (const double law_eps : {eps, 1.0}) {
    ControllerGains gains;
    gains.kp = 4.0;
    gains.kd = 4.0;
    gains.restitution = law_eps;
    gains.P = SynthesizeLyapunovMatrix(gains.kp, gains.kd, 0.5 * Eigen::Matrix2d::Identity());
    for (const State& x0 : {State(0.4, 1.0), State(0.8, -2.0), State(0.1, 3.0)}) {
      SCOPED_TRACE("law eps = " + std::to_string(law_eps) + ", x0 = (" + std::to_string(x0(0)) + ", " + std::to_string(x0(1)) + ")");
      const HybridProblem one = OnTheGeneratedReference(reference, G, eps, std::make_shared<DissipativeTrackingController>(gains), x0, 7.0);
      const MechanicalProblem n = AsNDof(
          one, model, reference,
          std::make_shared<MechanicalSwitchingLaw>(MatrixXd::Constant(1, 1, gains.kp), MatrixXd::Constant(1, 1, gains.kd),
                                                   MechanicalSwitchingLaw::KroneckerP(gains.P, impact.m_star), law_eps, impact));
      const auto [a, b] = RunBoth(one, n);
      ASSERT_TRUE(a.ReachedEnd()) << a.message;
      ASSERT_TRUE(b.ReachedEnd()) << b.message;
      EXPECT_EQ(a.arc.Count(EventKind::kSlidingStart), 0);
      const std::vector<double> ta = a.arc.PlantImpactTimes(), tb = b.ImpactTimes(EventCopy::kPlant);
      ASSERT_EQ(ta.size(), tb.size());
      for (std::size_t k = 0; k < ta.size(); ++k) EXPECT_NEAR(ta[k], tb[k], 1e-9) << k;
      const auto sa = ModeChanges(a), sb = ModeChanges(b);
      ASSERT_EQ(sa.size(), sb.size());
      for (std::size_t k = 0; k < sa.size(); ++k) {
        EXPECT_NEAR(sa[k].first, sb[k].first, 1e-9) << k;
        EXPECT_EQ(sa[k].second, sb[k].second) << k;
      }
      switches_seen += static_cast<int>(sa.size());
      const auto rows = MatchedRows(a, b);
      for (const auto& [g, s] : rows) {
        EXPECT_NEAR(g->x(0), s->x_q(0), 1e-8) << s->t;
        EXPECT_NEAR(g->x(1), s->x_v(0), 1e-8) << s->t;
        EXPECT_NEAR(g->u, s->u(0), 1e-7) << s->t;
        EXPECT_EQ(g->mode, s->mode) << s->t;
      }
      EXPECT_GE(rows.size(), 100u);
    }
  }
  EXPECT_GE(switches_seen, 6);  // the modes b and c were used
}

// Sliding motions (Filippov) in n DOF for n = 1 are the 1-DOF simulator's: on a paper-like
// example (weak gains k_p = 0.2, k_d = 0.4, where law (12) and the ideal law slide on V_b = V_a
// and V_c = V_a), the same sliding starts and ends and the same impacts, under CVODE and, for
// the n-DOF run, the exact flow (its sliding segments on CVODE).
TEST(MechanicalSimulator, OneDofSlidingMotionsEqualTheOneDofSimulators) {
  const double G = 10.0, eps = 0.5;
  const auto model = FallingMass(G, eps);
  auto reference = AnyReference(model, VectorXd::Zero(1), VectorXd::Constant(1, -10.0), 1.5);
  const ImpactLinearization impact = ImpactLinearization::At(*model, VectorXd::Zero(1));
  struct Case {
    double law_eps;
    State x0;
  };
  int slides = 0;
  for (const Case& c : {Case{eps, State(1.2, -3.4)}, Case{1.0, State(0.6, -0.2)}, Case{eps, State(3.0, 5.0)}}) {
    SCOPED_TRACE("law eps = " + std::to_string(c.law_eps) + ", x0 = (" + std::to_string(c.x0(0)) + ", " + std::to_string(c.x0(1)) + ")");
    ControllerGains gains;
    gains.kp = 0.2;
    gains.kd = 0.4;
    gains.restitution = c.law_eps;
    gains.P = SynthesizeLyapunovMatrix(gains.kp, gains.kd, Eigen::Matrix2d::Identity());
    const HybridProblem one = OnTheGeneratedReference(reference, G, eps, std::make_shared<DissipativeTrackingController>(gains), c.x0, 10.0);
    const SimulationResult a = HybridSimulator(Tight()).Simulate(one);
    ASSERT_TRUE(a.ReachedEnd()) << a.message;
    std::vector<std::pair<double, EventKind>> sa;
    for (const HybridEvent& e : a.arc.events) {
      if (e.kind == EventKind::kSlidingStart || e.kind == EventKind::kSlidingEnd) sa.emplace_back(e.t, e.kind);
    }
    for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kAffine}) {
      SCOPED_TRACE(ToString(m));
      const MechanicalProblem n = AsNDof(
          one, model, reference,
          std::make_shared<MechanicalSwitchingLaw>(MatrixXd::Constant(1, 1, gains.kp), MatrixXd::Constant(1, 1, gains.kd),
                                                   MechanicalSwitchingLaw::KroneckerP(gains.P, impact.m_star), c.law_eps, impact));
      const MechanicalResult b = MechanicalSimulator(Tight(m)).Simulate(n);
      ASSERT_TRUE(b.ReachedEnd()) << b.message;
      std::vector<std::pair<double, EventKind>> sb;
      for (const MechanicalEvent& e : b.events) {
        if (e.kind == EventKind::kSlidingStart || e.kind == EventKind::kSlidingEnd) sb.emplace_back(e.t, e.kind);
      }
      ASSERT_EQ(sa.size(), sb.size());
      for (std::size_t k = 0; k < sa.size(); ++k) {
        EXPECT_EQ(sa[k].second, sb[k].second) << k;
        EXPECT_NEAR(sa[k].first, sb[k].first, 1e-6) << k;
      }
      const std::vector<double> ta = a.arc.PlantImpactTimes(), tb = b.ImpactTimes(EventCopy::kPlant);
      ASSERT_EQ(ta.size(), tb.size());
      for (std::size_t k = 0; k < ta.size(); ++k) EXPECT_NEAR(ta[k], tb[k], 1e-6) << k;
      slides += static_cast<int>(sb.size());
    }
  }
  EXPECT_GE(slides, 8);
}

// Whether t is off the breakpoints of (14) (the apex and the impacts of (15)), where u and the
// mode have one value.
bool OffTheBreakpoints(const PaperExample& paper, double t) {
  const double apex = std::fmod(t, paper.ball.Period()) - paper.ball.ApexTime();
  return std::abs(apex) > 1e-9 && std::abs(std::remainder(t, paper.ball.Period())) > 1e-9;
}

// The paper's example (Section V) for `plant`: (14), (15), x0 = (2, 10), from `source`.
HybridProblem PaperProblem(const PaperExample& paper, std::shared_ptr<const Plant> plant, ReferenceSource source) {
  HybridProblem one;
  one.plant = std::move(plant);
  one.feedforward = paper.MakeFeedforward();
  one.closed_form_reference = paper.MakeReference();
  one.reference_source = source;
  one.r0 = paper.ReferenceStart();
  one.x0 = paper.x0;
  return one;
}

// Runs `one` with HybridSimulator and `n` with MechanicalSimulator (rtol = atol = `rtol`, rows
// every 0.05 s) and expects the same run: every impact of both copies (at least `min_impacts`
// each) and every mode switch (at least `min_switches`) within `tolerance` in time, and the rows within 10·tolerance (u
// within 100·tolerance where `u_is_one_valued(t)`; at a breakpoint u may take either piece's).
void ExpectTheSameRun(const HybridProblem& one, const MechanicalProblem& n, double tolerance, std::size_t min_impacts,
                      std::size_t min_switches, const std::function<bool(double)>& u_is_one_valued,
                      std::size_t* contact_events = nullptr, double rtol = 1e-11,
                      IntegrationMethod method = IntegrationMethod::kAdams) {
  const auto [a, b] = RunBoth(one, n, rtol, method);
  ASSERT_TRUE(a.ReachedEnd()) << a.message;
  ASSERT_TRUE(b.ReachedEnd()) << b.message;
  for (const EventCopy copy : {EventCopy::kReference, EventCopy::kPlant}) {
    const std::vector<double> ta = copy == EventCopy::kPlant ? a.arc.PlantImpactTimes() : a.arc.ReferenceImpactTimes();
    const std::vector<double> tb = b.ImpactTimes(copy);
    ASSERT_GE(ta.size(), min_impacts);
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t k = 0; k < ta.size(); ++k) EXPECT_NEAR(ta[k], tb[k], tolerance) << k;
  }
  const auto sa = ModeChanges(a), sb = ModeChanges(b);
  ASSERT_EQ(sa.size(), sb.size());
  EXPECT_GE(sa.size(), min_switches);
  const auto ca = ContactEvents(a), cb = ContactEvents(b);
  ASSERT_EQ(ca.size(), cb.size());
  if (contact_events != nullptr) *contact_events = ca.size();
  for (std::size_t k = 0; k < ca.size(); ++k) {
    EXPECT_EQ(std::get<0>(ca[k]), std::get<0>(cb[k])) << k;
    EXPECT_NEAR(std::get<1>(ca[k]), std::get<1>(cb[k]), tolerance) << k;
    EXPECT_NEAR(std::get<2>(ca[k]), std::get<2>(cb[k]), tolerance) << k;  // t∞ of the geometric series
  }
  for (std::size_t k = 0; k < sa.size(); ++k) {
    EXPECT_NEAR(sa[k].first, sb[k].first, tolerance) << k;
    EXPECT_EQ(sa[k].second, sb[k].second) << k;
  }
  const auto rows = MatchedRows(a, b);
  double worst = 0.0;
  for (const auto& [g, s] : rows) {
    worst = std::max({worst, std::abs(g->x(0) - s->x_q(0)), std::abs(g->x(1) - s->x_v(0)), std::abs(g->r(0) - s->r_q(0)),
                      std::abs(g->r(1) - s->r_v(0))});
    if (!u_is_one_valued(s->t)) continue;  // u and the mode at a breakpoint take either piece's
    EXPECT_NEAR(g->u, s->u(0), 100.0 * tolerance) << s->t;
    EXPECT_EQ(g->mode, s->mode) << s->t;
  }
  EXPECT_GE(rows.size(), static_cast<std::size_t>(0.9 * (one.t_end - one.t0) / kRowStep));
  EXPECT_LT(worst, 10.0 * tolerance);
}

// A plant that starts on the constraint moving into it is in the jump set: it jumps at t0, by
// the impact law, under every method (the integrators cannot see a crossing that starts at 0).
// The paper's example itself (Section V: gravity, the feedforward (14) with its apex breakpoint,
// the closed-form reference (15), x0 = (2, 10); 28.5 s, so that no impact falls on the horizon)
// reaches MechanicalSimulator as the n = 1 case: the plant through PlantMechanicalModel, the
// reference through TrajectoryMechanicalReference. With the closed form and with the integrated
// reference, PD (computed torque for M = 1, h = G: the paper's u_ff − k_p e − k_d ė), law (12)
// and the mirror law (MechanicalSwitchingLaw with P₂ ⊗ M* = P₂, q* = 0; ε and 1) give the 1-DOF
// simulator's impacts of both copies, mode switches and rows.
TEST(MechanicalSimulator, ThePapersExampleIsTheNEqualsOneCase) {
  const PaperExample paper;
  const ControllerGains gains = paper.MatchedGains();
  const auto plant = paper.MakePlant();
  const auto model = std::make_shared<PlantMechanicalModel>(plant);
  const auto reference = std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), paper.MakeFeedforward(), plant->force_ptr());
  const ImpactLinearization impact = ImpactLinearization::At(*model, VectorXd::Zero(1));
  for (const ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    for (const double law_eps : {0.0, gains.restitution, 1.0}) {  // PD, law (12), the mirror law
      const bool switched = law_eps > 0.0;
      SCOPED_TRACE(std::string(source == ReferenceSource::kClosedForm ? "closed form" : "integrated") +
                   (switched ? ", switched law with eps " + std::to_string(law_eps) : ", PD"));
      HybridProblem one = PaperProblem(paper, plant, source);
      one.t_end = 28.5;
      MechanicalProblem n = AsNDof(one, model, reference, nullptr);
      if (switched) {
        ControllerGains law_gains = gains;
        law_gains.restitution = law_eps;
        one.controller = std::make_shared<DissipativeTrackingController>(law_gains);
        n.law = std::make_shared<MechanicalSwitchingLaw>(MatrixXd::Constant(1, 1, gains.kp), MatrixXd::Constant(1, 1, gains.kd),
                                                         MechanicalSwitchingLaw::KroneckerP(gains.P, impact.m_star), law_eps,
                                                         impact);
      } else {
        one.controller = std::make_shared<PdController>(gains);
        n.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(1, gains.kp, gains.kd));
      }
      // The integrated reference is open-loop unstable in its impact times: u_ff switches at
      // fixed times, and an impact δ early comes about 3.4 δ early one period later (observed in
      // both simulators). Under law (12) the n-DOF run's first reference impact is 1e-11 s early
      // (within rtol = 1e-11; the segments differ: the plant's mode switches restart both
      // copies), and the gap to the 1-DOF run grows to 3e-7 s by t = 27.
      const double tolerance = source == ReferenceSource::kIntegrated && switched ? 1e-6 : 1e-9;
      // u at a breakpoint of (14) is two-valued: the 1-DOF grid row there has the piece before
      // it, the n-DOF one the piece after.
      std::size_t contact_events = 0;
      ExpectTheSameRun(
          one, n, tolerance, 9, switched ? 5 : 0,
          [&](double t) { return OffTheBreakpoints(paper, t); },
          &contact_events);
      // The PD's impacts accumulate: zeno, then stick from t∞ (it stays on the constraint).
      if (!switched) {
        EXPECT_EQ(contact_events, 2u);
      }
    }
  }
  // The exact flow needs polynomial flights (ReferenceTimeBasis) for a closed form: refused for
  // (15), by name. (The integrated copy under (14) needs none: the test below.)
  HybridProblem one;
  one.reference_source = ReferenceSource::kClosedForm;
  one.x0 = paper.x0;
  const MechanicalProblem n = AsNDof(one, model, reference, std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(1, gains.kp, gains.kd)));
  SimulatorOptions affine;
  affine.method = IntegrationMethod::kAffine;
  try {
    MechanicalSimulator(affine).Simulate(n);
    ADD_FAILURE() << "affine accepted the closed form (15)";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Violated constraint: the generated reference (polynomial flights)"), std::string::npos) << e.what();
  }
}

// A plant force with breakpoints (a lift of 1 m/s² from t = 4.3, a damper from t = 13.1) reaches
// MechanicalSimulator through PlantMechanicalModel's pieces: the run stops at each breakpoint and
// every h of a segment is its piece, in the plant's flow, the law's computed torque and the
// closed-form reference's r̈ = f + u_ff, as in the 1-DOF simulator.
TEST(MechanicalSimulator, APlantForceWithBreakpointsIsTheNEqualsOneCase) {
  const PaperExample paper;
  const ControllerGains gains = paper.MatchedGains();
  const auto force = std::make_shared<ExpressionForce>("piece == 1 ? -G + 1 : (piece == 2 ? -G - 0.05 * x2 : -G)",
                                                       std::map<std::string, double>{{"G", 10.0}},
                                                       BreakpointSchedule{{4.3, 13.1}, 0.0});
  const auto plant = std::make_shared<Plant>(force, paper.ball.restitution);
  const auto model = std::make_shared<PlantMechanicalModel>(plant);
  EXPECT_EQ(model->NextBreakpoint(0.0), 4.3);
  EXPECT_EQ(model->Piece(4.3, 13.1), 1);
  VectorXd h;
  model->CalcBiasTermOnPiece(5.0, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, 2.0), 2, &h);
  EXPECT_DOUBLE_EQ(h(0), 10.0 + 0.1);
  model->CalcBiasTerm(13.1, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, 2.0), &h);  // the piece after t
  EXPECT_DOUBLE_EQ(h(0), 10.0 + 0.1);
  const auto reference = std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), paper.MakeFeedforward(), force);
  const ImpactLinearization impact = ImpactLinearization::At(*model, VectorXd::Zero(1));
  for (const ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    for (const bool switched : {false, true}) {
      SCOPED_TRACE(std::string(source == ReferenceSource::kClosedForm ? "closed form" : "integrated") +
                   (switched ? ", law (12)" : ", PD"));
      HybridProblem one = PaperProblem(paper, plant, source);
      // The integrated reference follows the changed force, under a u_ff made for f = −G: it
      // loses height at every impact after 4.3 s and violates Assumption 1 at t = 20.3.
      one.t_end = source == ReferenceSource::kIntegrated ? 19.0 : 28.5;
      MechanicalProblem n = AsNDof(one, model, reference, nullptr);
      if (switched) {
        one.controller = std::make_shared<DissipativeTrackingController>(gains);
        n.law = std::make_shared<MechanicalSwitchingLaw>(MatrixXd::Constant(1, 1, gains.kp), MatrixXd::Constant(1, 1, gains.kd),
                                                         MechanicalSwitchingLaw::KroneckerP(gains.P, impact.m_star),
                                                         gains.restitution, impact);
      } else {
        one.controller = std::make_shared<PdController>(gains);
        n.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(1, gains.kp, gains.kd));
      }
      // As on the paper's example: the integrated reference's impact times drift apart under
      // the switched law at integration accuracy (open-loop unstable).
      const double tolerance = source == ReferenceSource::kIntegrated && switched ? 1e-6 : 1e-9;
      ExpectTheSameRun(one, n, tolerance, 6, 0, [&](double t) {
        return OffTheBreakpoints(paper, t) && std::abs(t - 4.3) > 1e-9 && std::abs(t - 13.1) > 1e-9;
      });
    }
  }
}

// Every 1-DOF law reaches MechanicalSimulator through OneDofTrackingLaw, with its own switching
// functions, rates and modes, its memory included: the registry's pd, ideal, dissipative and
// dissipative-printed and the custom-law example's hysteresis variant of (12) (NextMode depends
// on the current mode; η = 0.1), on the paper's example with both reference sources.
TEST(MechanicalSimulator, EveryOneDofLawRunsThroughTheNDofSimulator) {
  const PaperExample paper;
  const ControllerGains gains = paper.MatchedGains();
  const auto plant = paper.MakePlant();
  const auto model = std::make_shared<PlantMechanicalModel>(plant);
  const auto reference = std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), paper.MakeFeedforward(), plant->force_ptr());
  std::vector<std::shared_ptr<const TrackingController>> laws;
  for (const char* name : {"pd", "ideal", "dissipative", "dissipative-printed"}) {
    laws.push_back(ControllerRegistry::BuiltIn().Create(name, gains));
  }
  laws.push_back(std::make_shared<HysteresisLaw>(gains, 0.1));
  for (const ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    for (const auto& law : laws) {
      SCOPED_TRACE(std::string(source == ReferenceSource::kClosedForm ? "closed form, " : "integrated, ") + law->Name());
      HybridProblem one = PaperProblem(paper, plant, source);
      one.t_end = 28.5;
      one.controller = law;
      const MechanicalProblem n = AsNDof(one, model, reference, std::make_shared<OneDofTrackingLaw>(law));
      const bool switched = law->NumSwitchingFunctions() > 0;
      // The integrated reference's impact times are open-loop unstable (see above).
      const double tolerance = source == ReferenceSource::kIntegrated && switched ? 1e-6 : 1e-9;
      ExpectTheSameRun(one, n, tolerance, 9, switched ? 5 : 0, [&](double t) { return OffTheBreakpoints(paper, t); });
    }
  }
  // From x(0) = (1, −1), where (12) slides on V_c = V_a, the hysteresis law's memory decides
  // its modes (test CustomLaw.HysteresisBandAvoidsTheSlidingMotion): the same switches, the
  // first at the apex breakpoint t = 2 (where s_0 = r2 crosses zero), in both runs at t = 2
  // exactly. At rtol = 1e-11 the plant impact that follows differs by 2.3e-9 s: integration
  // error (the two loops restart at different roots), which falls below 1e-10 at 1e-13.
  {
    HybridProblem one = PaperProblem(paper, plant, ReferenceSource::kClosedForm);
    one.x0 = State(1.0, -1.0);
    one.t_end = 28.5;
    one.controller = laws.back();
    const MechanicalProblem n = AsNDof(one, model, reference, std::make_shared<OneDofTrackingLaw>(laws.back()));
    std::size_t contact_events = 0;
    ExpectTheSameRun(
        one, n, 1e-10, 9, 3, [&](double t) { return OffTheBreakpoints(paper, t); }, &contact_events, 1e-13);
  }
  // Not for a model other than the plant (1), nor for a law that reads the impact history.
  const auto law = std::make_shared<OneDofTrackingLaw>(laws[0]);
  // (The exact flow: ThePapersExampleUnderTheExactFlowIsTheNEqualsOneCase.)
  const auto mass = FallingMass(10.0, 0.5);
  PlantTerms x;
  x.q = x.v = x.h = VectorXd::Zero(1);
  x.M = MatrixXd::Constant(1, 1, 2.0);
  EXPECT_THROW(law->Control(*mass, 0.0, x.q, x.v, x.q, x), std::invalid_argument);
  EXPECT_THROW(OneDofTrackingLaw(ControllerRegistry::BuiltIn().Create("reference-spreading", gains)), std::invalid_argument);
}

// Under method affine the paper's example with the integrated reference is affine as it stands
// (gravity, u_ff of (14) constant on its pieces, every built-in law affine between events), so
// the n-DOF run needs no time basis: the 4-state extended system (6), as in 1 DOF. Both runs are
// the exact flow with certified roots, so they agree to rounding, amplified only by the
// integrated reference's open-loop growth (≈ 3.4× per period). Every impact of both copies,
// every mode switch, the PD's zeno and stick at t∞ agree to 1e-11 (observed: 2e-13 for the PD,
// 1e-14 for the switched laws), the rows to 1e-10.
TEST(MechanicalSimulator, ThePapersExampleUnderTheExactFlowIsTheNEqualsOneCase) {
  const PaperExample paper;
  const ControllerGains gains = paper.MatchedGains();
  const auto plant = paper.MakePlant();
  const auto model = std::make_shared<PlantMechanicalModel>(plant);
  const auto reference = std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), paper.MakeFeedforward(), plant->force_ptr());
  ASSERT_TRUE(reference->FeedforwardConstantOnPieces());
  for (const char* name : {"pd", "ideal", "dissipative", "dissipative-printed"}) {
    SCOPED_TRACE(name);
    const auto law = ControllerRegistry::BuiltIn().Create(name, gains);
    HybridProblem one = PaperProblem(paper, plant, ReferenceSource::kIntegrated);
    one.t_end = 28.5;
    one.controller = law;
    const MechanicalProblem n = AsNDof(one, model, reference, std::make_shared<OneDofTrackingLaw>(law));
    const bool switched = law->NumSwitchingFunctions() > 0;
    std::size_t contact_events = 0;
    ExpectTheSameRun(
        one, n, 1e-11, 9, switched ? 5 : 0, [&](double t) { return OffTheBreakpoints(paper, t); }, &contact_events, 1e-11,
        IntegrationMethod::kAffine);
    if (!switched) {
      EXPECT_EQ(contact_events, 2u);  // zeno, then stick
    }
  }
  // A feedforward that is not constant on its pieces still needs the generated reference's
  // basis: refused, naming both ways out.
  const auto ramp = std::make_shared<ExpressionForce>("0.1 * t", std::map<std::string, double>{});
  ASSERT_FALSE(ramp->IsAffine());
  HybridProblem one = PaperProblem(paper, plant, ReferenceSource::kIntegrated);
  one.controller = ControllerRegistry::BuiltIn().Create("pd", gains);
  const MechanicalProblem n = AsNDof(
      one, model, std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), ramp, plant->force_ptr()),
      std::make_shared<OneDofTrackingLaw>(one.controller));
  SimulatorOptions affine;
  affine.method = IntegrationMethod::kAffine;
  try {
    MechanicalSimulator(affine).Simulate(n);
    ADD_FAILURE() << "affine accepted a feedforward that varies within its pieces";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("or the integrated reference under a feedforward constant on its pieces"),
              std::string::npos)
        << e.what();
  }
}

// A law whose mode switches at t = 1 (s = t − 1) from u = 0 to u = 20 under gravity G = 10: the
// plant rests on the constraint (f + u = −10 ≤ 0, (2); λ = 10 in n DOF) until the switch makes
// f + u = 10 > 0 (λ = −10), which must release it at once: x1(t) = 5 (t − 1)² after. The
// lift-off function jumps across zero at the switch, where no integrator step sees it cross;
// both simulators used to keep the plant on the constraint, pulled up by u = 20, to the horizon.
// The sampled law's update releases it at the same stop, by the same rule (one place in each
// loop: the segment's start after every stop at that time).
class ReleaseAtOneSecond final : public TrackingController {
 public:
  std::string Name() const override { return "release"; }
  double Restitution() const override { return 0.5; }
  int NumSwitchingFunctions() const override { return 1; }
  void SwitchingFunctions(double t, const State&, const State&, double* s) const override { s[0] = t - 1.0; }
  bool SwitchingRates(double, const State&, const State&, const State&, const State&, double* s_dot) const override {
    s_dot[0] = 1.0;
    return true;
  }
  int ModeFromSigns(const int* signs) const override { return signs[0] >= 0 ? 1 : 0; }
  double Control(double, const State&, const State&, const ModelTerms&, int mode) const override {
    return mode == 1 ? 20.0 : 0.0;
  }
};

TEST(MechanicalSimulator, AModeSwitchThatMakesTheContactForcePullReleasesThePlantInBothSimulators) {
  const PaperExample paper;
  const auto plant = paper.MakePlant();
  auto lift_off = [](const auto& events) {
    for (const auto& e : events) {
      if (e.kind == EventKind::kLiftOff) return e.t;
    }
    return -1.0;
  };
  // The continuous law (the switch at a root), and the law sampled every 0.25 s (its update at
  // t = 1 the stop that releases the plant).
  for (const double h : {0.0, 0.25}) {
    SCOPED_TRACE("sample period " + std::to_string(h));
    HybridProblem one = PaperProblem(paper, plant, ReferenceSource::kClosedForm);
    one.controller = std::make_shared<ReleaseAtOneSecond>();
    one.x0 = State(0.0, 0.0);
    one.t_end = 2.0;
    one.implementation.sample_period = h;
    MechanicalProblem n = AsNDof(
        one, std::make_shared<PlantMechanicalModel>(plant),
        std::make_shared<TrajectoryMechanicalReference>(paper.MakeReference(), paper.MakeFeedforward(), plant->force_ptr()),
        std::make_shared<OneDofTrackingLaw>(one.controller));
    n.implementation.sample_period = h;
    const auto [a, b] = RunBoth(one, n);
    ASSERT_TRUE(a.ReachedEnd()) << a.message;
    ASSERT_TRUE(b.ReachedEnd()) << b.message;
    EXPECT_NEAR(lift_off(a.arc.events), 1.0, 1e-12);
    EXPECT_NEAR(lift_off(b.events), 1.0, 1e-12);
    EXPECT_EQ(a.arc.Count(EventKind::kLiftOff), 1);
    EXPECT_EQ(std::count_if(b.events.begin(), b.events.end(), [](const MechanicalEvent& e) { return e.kind == EventKind::kLiftOff; }), 1);
    int rows = 0;
    for (const ArcSample& g : a.arc.samples) {
      if (g.kind != SampleKind::kGrid || g.t <= 1.0) continue;
      EXPECT_NEAR(g.x(0), 5.0 * (g.t - 1.0) * (g.t - 1.0), 1e-8) << g.t;
      ++rows;
    }
    for (const MechanicalSample& s : b.samples) {
      if (s.t <= 1.0) continue;
      EXPECT_NEAR(s.x_q(0), 5.0 * (s.t - 1.0) * (s.t - 1.0), 1e-8) << s.t;
      EXPECT_FALSE(s.contact) << s.t;
      ++rows;
    }
    EXPECT_GE(rows, 30);
  }
}

}  // namespace
}  // namespace hytrack
