// Tests of the hybrid simulator against closed forms.

#include <cmath>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/models/callable_force.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using testing::BangBangLaw;
using testing::SetR0;
using testing::SetX0;
using testing::X;
using testing::ZeroLaw;

constexpr double kG = 10.0;

HybridProblem FreeBallProblem(double eps, State x0, double t_end) {
  HybridProblem p;
  p.model = std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(StandardForce::Gravity(kG)), eps);
  p.law = std::make_shared<ZeroLaw>();
  SetX0(&p, x0);
  p.t_end = t_end;
  return p;
}

SimulatorOptions TightOptions() {
  SimulatorOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  return o;
}

// A ball dropped from height h: first impact at t1 = sqrt(2h/G) with speed v1 = sqrt(2Gh); after
// impact k its speed is ε^k v1 and the next impact follows 2 ε^k v1 / G later.
TEST(Simulator, FreeBallImpactTimesAndVelocityDecay) {
  const double eps = 0.8, h = 1.0;
  const Simulator sim(TightOptions());
  const SimulationResult res = sim.Simulate(FreeBallProblem(eps, State(h, 0.0), 3.0));
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const double v1 = std::sqrt(2.0 * kG * h);
  double t_expected = std::sqrt(2.0 * h / kG);
  double speed = v1;
  int k = 0;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind != EventKind::kImpact) continue;
    ASSERT_EQ(e.copy, EventCopy::kPlant);
    EXPECT_NEAR(e.t, t_expected, 1e-9) << "impact " << k;
    EXPECT_NEAR(e.pre.v(0), -speed, 1e-9 * v1) << "pre-impact velocity " << k;
    EXPECT_NEAR(e.post.v(0), eps * speed, 1e-9 * v1) << "post-impact velocity " << k;
    EXPECT_EQ(e.j_x, k + 1);
    speed *= eps;
    t_expected += 2.0 * speed / kG;
    ++k;
  }
  // 3 s hold impacts 1..n with t_n ≤ 3 < t_{n+1}.
  EXPECT_GE(k, 4);
  EXPECT_GT(t_expected, 3.0 - 1e-9);
}

TEST(Simulator, FreeFlightBetweenImpactsOnTheGrid) {
  SimulatorOptions o = TightOptions();
  o.output_dt = 0.01;
  const Simulator sim(o);
  const double h = 2.0;
  const SimulationResult res = sim.Simulate(FreeBallProblem(0.5, State(h, 0.0), 0.6));
  ASSERT_TRUE(res.ReachedEnd());
  const double t1 = std::sqrt(2.0 * h / kG);  // 0.632 > 0.6: pure free fall
  ASSERT_GT(t1, 0.6);
  int grid_rows = 0;
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid) continue;
    ++grid_rows;
    EXPECT_NEAR(s.q(0), h - 0.5 * kG * s.t * s.t, 1e-10) << "t = " << s.t;
    EXPECT_NEAR(s.v(0), -kG * s.t, 1e-10) << "t = " << s.t;
  }
  EXPECT_EQ(grid_rows, 61);
}

// Accumulation of a free ball launched upward at v0 from the ground at t0 = 0:
// t∞ = t0 + 2 v0 / (G (1 − ε)).
TEST(Simulator, ZenoAccumulationTimeMatchesClosedForm) {
  for (double eps : {0.5, 0.8}) {
    const double v0 = 3.0;
    const Simulator sim(TightOptions());
    const SimulationResult res = sim.Simulate(FreeBallProblem(eps, State(0.0, v0), 10.0));
    ASSERT_TRUE(res.ReachedEnd()) << res.message;
    const double t_inf = 2.0 * v0 / (kG * (1.0 - eps));
    const auto intervals = res.arc.StickingIntervals();
    ASSERT_EQ(intervals.size(), 1u);
    EXPECT_NEAR(intervals[0].start, t_inf, 1e-9) << "eps = " << eps;
    EXPECT_TRUE(intervals[0].open());
    EXPECT_EQ(res.arc.Count(EventKind::kZeno), 1);
    // At rest on the constraint after that, with contact force λ = G (2).
    const ArcSample& last = res.arc.samples.back();
    EXPECT_EQ(last.q(0), 0.0);
    EXPECT_EQ(last.v(0), 0.0);
    EXPECT_NEAR(last.lambda, kG, 1e-12);
  }
}

// A ball at rest under f = −G + A t sticks (λ = G − A t ≥ 0) until t_l = G/A, then lifts off
// and rises as x1 = A (t − t_l)³ / 6.
TEST(Simulator, StickAndLiftOffUnderARampForce) {
  const double A = 4.0, t_lift = kG / A;
  HybridProblem p = FreeBallProblem(0.5, State(0.0, 0.0), 3.5);
  auto ramp = std::make_shared<CallableForce>([A](double t, double, double) { return -kG + A * t; });
  p.model = std::make_shared<OneDofPlant>(ramp, 0.5);
  SimulatorOptions o = TightOptions();
  o.output_dt = 0.05;
  const SimulationResult res = Simulator(o).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const auto intervals = res.arc.StickingIntervals();
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_EQ(intervals[0].start, 0.0);
  EXPECT_NEAR(intervals[0].end, t_lift, 1e-9);
  for (const ArcSample& s : res.arc.samples) {
    if (s.t < t_lift) {
      EXPECT_EQ(s.q(0), 0.0);
      EXPECT_NEAR(s.lambda, kG - A * s.t, 1e-9);
    } else if (s.kind == SampleKind::kGrid) {
      const double d = s.t - t_lift;
      EXPECT_NEAR(s.q(0), A * d * d * d / 6.0, 1e-9) << "t = " << s.t;
      EXPECT_NEAR(s.v(0), A * d * d / 2.0, 1e-9) << "t = " << s.t;
    }
  }
}

// Identical copies: x(0) = r(0) under law (12) gives u = u_ff, so both copies follow the same
// solution, hit the constraint in the same CVODE root return and keep j_r = j_x.
TEST(Simulator, IdenticalCopiesImpactTogether) {
  const PaperExample ex;
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.law = testing::PaperLaw("dissipative", ex);
  SetR0(&p, ex.ReferenceStart());
  SetX0(&p, ex.ReferenceStart());
  p.t_end = 28.5;  // between the impacts at 27 and 30: exactly 9 impacts, 3, 6, …, 27
  SimulatorOptions o;
  o.output_dt = 0.01;
  const SimulationResult res = Simulator(o).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  int impacts = 0;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kImpact) {
      EXPECT_EQ(e.copy, EventCopy::kBoth) << "t = " << e.t;
      ++impacts;
    }
  }
  EXPECT_EQ(impacts, 9);
  for (const ArcSample& s : res.arc.samples) {
    EXPECT_EQ(s.j_r, s.j_x);
    EXPECT_EQ(s.q, s.r_q);
    EXPECT_EQ(s.v, s.r_v);
  }
}

// The feedforward (14) switches at t = 3k + 2 and t = 3k (v = 5, ε = 1/2, G = 10): the simulator
// stops exactly there.
TEST(Simulator, FeedforwardBreakpointsAreHitExactly) {
  const PaperExample ex;
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.reference_source = ReferenceSource::kClosedForm;
  p.law = testing::PaperLaw("dissipative", ex);
  SetX0(&p, State(2.0, 10.0));
  p.t_end = 12.0;
  const SimulationResult res = Simulator().Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  std::vector<double> breaks;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kBreakpoint) breaks.push_back(e.t);
  }
  const std::vector<double> expected = {2.0, 3.0, 5.0, 6.0, 8.0, 9.0, 11.0};
  ASSERT_EQ(breaks.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(breaks[i], expected[i]);
  // The closed-form reference jumps exactly at its impact times, counted in j_r.
  const std::vector<double> ref = res.arc.ReferenceImpactTimes();
  ASSERT_EQ(ref.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(ref[k], 3.0 * (k + 1));
}

// Bang-bang u = +1 below x1 = 1 and −1 above, f = 0, from (0.5, 0): x1 reaches 1 at t = 1 with
// speed 1, then returns every 2 s: switches at t = 1, 3, 5, … .
TEST(Simulator, ModeLockedBetweenSwitchingRoots) {
  HybridProblem p = FreeBallProblem(0.5, State(0.5, 0.0), 8.0);
  p.model = std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(StandardForceParameters{}), 0.5);
  p.law = std::make_shared<BangBangLaw>(1.0, -1.0, +1.0);
  SimulatorOptions o = TightOptions();
  o.output_dt = 0.1;
  const SimulationResult res = Simulator(o).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  std::vector<double> switches;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kModeSwitch) switches.push_back(e.t);
  }
  ASSERT_EQ(switches.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(switches[k], 1.0 + 2.0 * k, 1e-9);
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid) continue;
    if (s.t <= 1.0) {
      EXPECT_NEAR(s.q(0), 0.5 + 0.5 * s.t * s.t, 1e-9);
      EXPECT_EQ(s.mode, 1);
    } else if (s.t > 1.0 + 1e-9 && s.t < 3.0 - 1e-9) {
      const double d = s.t - 1.0;
      EXPECT_NEAR(s.q(0), 1.0 + d - 0.5 * d * d, 1e-9);
      EXPECT_EQ(s.mode, 0);
    }
  }
}

// u = −1 when x2 ≥ 0 and +1 when x2 < 0 slides on x2 = 0: switches pile up at one time.
TEST(Simulator, ChatteringIsDetected) {
  HybridProblem p = FreeBallProblem(0.5, State(1.0, 0.5), 2.0);
  p.model = std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(StandardForceParameters{}), 0.5);
  p.law = std::make_shared<BangBangLaw>(0.0, -1.0, +1.0, /*on_velocity=*/true);
  const SimulationResult res = Simulator().Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kChattering);
  EXPECT_NEAR(res.end_time, 0.5, 1e-6);  // x2 = 0.5 − t reaches 0 at t = 0.5
  EXPECT_NE(res.message.find("chattering"), std::string::npos);
}

// The integrated reference against the closed form (15) over its first impacts.
TEST(Simulator, IntegratedReferenceMatchesClosedFormOverFirstImpacts) {
  const PaperExample ex;
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.law = testing::PaperLaw("dissipative", ex);
  SetR0(&p, ex.ReferenceStart());
  SetX0(&p, State(2.0, 10.0));
  p.t_end = 9.5;
  SimulatorOptions o = TightOptions();
  o.output_dt = 0.01;
  const SimulationResult res = Simulator(o).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const std::vector<double> ref = res.arc.ReferenceImpactTimes();
  ASSERT_EQ(ref.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ref[k], 3.0 * (k + 1), 1e-8);
  EXPECT_LT(res.reference_impact_drift, 1e-8);
  const auto closed = ex.MakeReference();
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid) continue;
    const State rc = closed->Evaluate(s.t, s.j_r);
    EXPECT_NEAR(s.r_q(0), rc(0), 1e-8) << "t = " << s.t;
    EXPECT_NEAR(s.r_v(0), rc(1), 1e-7) << "t = " << s.t;
  }
}

TEST(Simulator, OptionsAreValidatedInOnePlace) {
  SimulatorOptions o;
  o.rtol = -1.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("SimulatorOptions::rtol = -1"), std::string::npos) << error;
  EXPECT_THROW(Simulator{o}, std::invalid_argument);
  SimulatorOptions defaults;
  EXPECT_TRUE(defaults.IsValid(&error)) << error;
  SimulatorOptions bad_events;
  bad_events.max_events = 0;
  EXPECT_FALSE(bad_events.IsValid(&error));
  EXPECT_NE(error.find("max_events"), std::string::npos);
}

TEST(Simulator, ProblemIsValidated) {
  HybridProblem p = FreeBallProblem(0.5, State(-0.1, 0.0), 1.0);
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("q0 = [-0.1]. Violated constraint: outside the constraint"), std::string::npos) << error;
  EXPECT_THROW(Simulator().Simulate(p), std::invalid_argument);
}

// A force that throws after t = 1: the run ends with kModelFailure and keeps the arc to t ≈ 1.
TEST(Simulator, ModelFailureKeepsThePartialArc) {
  HybridProblem p = FreeBallProblem(0.5, State(100.0, 0.0), 3.0);
  auto failing = std::make_shared<CallableForce>([](double t, double, double) {
    if (t > 1.0) throw std::runtime_error("sensor lost");
    return -kG;
  });
  p.model = std::make_shared<OneDofPlant>(failing, 0.5);
  SimulatorOptions o;
  o.output_dt = 0.1;
  const SimulationResult res = Simulator(o).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kModelFailure);
  EXPECT_NE(res.message.find("sensor lost"), std::string::npos) << res.message;
  EXPECT_GE(res.end_time, 0.9);
  EXPECT_LE(res.end_time, 1.0 + 1e-9);
  int grid_rows = 0;
  for (const ArcSample& s : res.arc.samples) grid_rows += s.kind == SampleKind::kGrid ? 1 : 0;
  EXPECT_GE(grid_rows, 10);  // t = 0, 0.1, …, 0.9 at least
}

// A root function that fails (here the controller's switching function) is a model failure
// with the time and the state; the arc up to it is kept.
TEST(Simulator, RootFunctionFailureKeepsThePartialArc) {
  class FailingSwitch final : public TrackingLaw {
   public:
    std::string Name() const override { return "failing-switch"; }
    bool NeedsReference() const override { return false; }
    int NumSwitchingFunctions() const override { return 1; }
    void SwitchingFunctions(const LawInput& in, double* s) const override {
      if (in.t > 0.5) throw std::runtime_error("encoder fault");
      s[0] = in.q(0) - 1000.0;  // never zero on this run
    }
    int ModeFromSigns(const int*) const override { return 0; }
    void Control(const LawInput&, int, Eigen::Ref<Eigen::VectorXd> u) const override { u.setZero(); }
  };
  HybridProblem p = FreeBallProblem(0.5, State(100.0, 0.0), 3.0);
  p.law = std::make_shared<FailingSwitch>();
  SimulatorOptions o;
  o.output_dt = 0.1;
  const SimulationResult res = Simulator(o).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kModelFailure);
  EXPECT_NE(res.message.find("root function"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("encoder fault"), std::string::npos) << res.message;
  EXPECT_LE(res.end_time, 0.5 + 1e-9);
  ASSERT_FALSE(res.arc.samples.empty());
  // Free fall up to the failure: x1 = 100 − G t²/2 on the grid rows.
  for (const ArcSample& a : res.arc.samples) EXPECT_NEAR(a.q(0), 100.0 - 0.5 * kG * a.t * a.t, 1e-8);
}

// The event limit ends the run with its status at the first event beyond max_events; the impacts
// recorded are the closed-form ones of a free ball dropped from h: t_1 = √(2h/G), then each
// flight lasts 2ε^k v_1 / G.
TEST(Simulator, EventLimitKeepsThePartialArc) {
  const double h = 5.0, eps = 0.9;
  SimulatorOptions o = TightOptions();
  o.max_events = 4;
  const SimulationResult res = Simulator(o).Simulate(FreeBallProblem(eps, State(h, 0.0), 100.0));
  EXPECT_EQ(res.status, SimulationStatus::kEventLimit) << res.message;
  const std::vector<double> impacts = res.arc.PlantImpactTimes();
  ASSERT_EQ(impacts.size(), 5u);  // max_events = 4 allowed, the fifth ends the run
  const double v1 = std::sqrt(2.0 * kG * h);
  double t = v1 / kG;
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(impacts[static_cast<std::size_t>(k)], t, 1e-8) << k;
    t += 2.0 * std::pow(eps, k + 1) * v1 / kG;
  }
  EXPECT_NEAR(res.end_time, impacts.back(), 1e-12);
}

// A NaN from the force under BDF (Newton iteration, where SUNDIALS treats a failing right-hand
// side as recoverable) still ends the run at once with model_failure and the partial arc.
TEST(Simulator, ModelFailureUnderBdf) {
  HybridProblem p = FreeBallProblem(0.5, State(100.0, 0.0), 3.0);
  p.model = std::make_shared<OneDofPlant>(std::make_shared<CallableForce>([](double t, double, double) {
                                      return t > 1.0 ? std::nan("") : -kG;
                                    }),
                                    0.5);
  SimulatorOptions o;
  o.method = IntegrationMethod::kBdf;
  o.output_dt = 0.1;
  const SimulationResult res = Simulator(o).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kModelFailure);
  EXPECT_NE(res.message.find("not finite"), std::string::npos) << res.message;
  EXPECT_LE(res.end_time, 1.0 + 1e-9);
  EXPECT_GE(res.arc.samples.size(), 10u);
}

// CVODE's error-test failure at the minimum step (a step bound the problem cannot meet) is a
// solver_failure naming CVODE's flag, with the state at the last accepted point.
TEST(Simulator, ErrorTestFailureAtMinimumStepIsASolverFailure) {
  HybridProblem p = FreeBallProblem(0.5, State(100.0, 0.0), 3.0);
  p.model = std::make_shared<OneDofPlant>(std::make_shared<CallableForce>([](double t, double, double) {
                                      return -kG + 1e3 * std::sin(1e3 * t);
                                    }),
                                    0.5);
  SimulatorOptions o = TightOptions();
  o.min_step = 0.05;
  const SimulationResult res = Simulator(o).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kSolverFailure);
  EXPECT_NE(res.message.find("CV_ERR_FAILURE"), std::string::npos) << res.message;
  ASSERT_FALSE(res.arc.samples.empty());
  EXPECT_EQ(res.arc.samples.back().t, res.end_time);
}

// CVODE giving up (too much work) is a status with CVODE's flag name, not an exception.
TEST(Simulator, SolverFailureKeepsThePartialArc) {
  HybridProblem p = FreeBallProblem(0.5, State(100.0, 0.0), 3.0);
  auto wiggly = std::make_shared<CallableForce>(
      [](double t, double, double) { return -kG + 1e3 * std::sin(1e4 * t); });
  p.model = std::make_shared<OneDofPlant>(wiggly, 0.5);
  SimulatorOptions o = TightOptions();
  o.max_steps = 2000;
  o.output_dt = 1e-3;
  const SimulationResult res = Simulator(o).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kSolverFailure);
  EXPECT_NE(res.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << res.message;
  EXPECT_GT(res.end_time, 0.0);
  EXPECT_GT(res.arc.samples.size(), 10u);
  // max_steps bounds the integrator's returns (steps, and extrema of root functions, which
  // are watched too): the one that crossed the limit is kept, and CVODE took at most that many.
  EXPECT_LE(res.stats.steps, 2000 + 1);
  EXPECT_GT(res.stats.steps, 1000);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// An integrated reference without feedforward is a free ball: its impacts accumulate at
// t∞ = t1 + 2 ε v1 / (G (1 − ε)) (dropped from h: t1 = √(2h/G), v1 = √(2Gh)), which violates
// Assumption 1; the run stops there with that status.
TEST(Simulator, ReferenceAccumulationViolatesAssumptionOne) {
  const double eps = 0.5, h = 1.0;
  HybridProblem p;
  const auto gravity = std::make_shared<StandardForce>(StandardForce::Gravity(kG));
  p.model = std::make_shared<OneDofPlant>(gravity, eps);
  p.reference = std::make_shared<OneDofReference>(nullptr, nullptr, gravity);  // u_ff = 0
  p.law = std::make_shared<ZeroLaw>();
  SetR0(&p, State(h, 0.0));
  SetX0(&p, State(5.0, 0.0));
  p.t_end = 10.0;
  const SimulationResult res = Simulator(TightOptions()).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kReferenceViolatesAssumption1);
  const double t1 = std::sqrt(2.0 * h / kG), v1 = std::sqrt(2.0 * kG * h);
  const double t_inf = t1 + 2.0 * eps * v1 / (kG * (1.0 - eps));
  // It stops at the first bounce no higher than zeno_height, i.e. with speed ≤ √(2 G zeno_height),
  // whose remaining series lasts at most 2√(2 G zeno_height) / (G (1 − ε)).
  const double tail = 2.0 * std::sqrt(2.0 * kG * SimulatorOptions().zeno_height) / (kG * (1.0 - eps));
  EXPECT_LT(res.end_time, t_inf);
  EXPECT_GT(res.end_time, t_inf - tail);
  EXPECT_NE(res.message.find("Assumption 1"), std::string::npos);
}

// The built-in spring f = −k (x1 − x_rest) from x(0) = (x_rest − a, 0) oscillates as
// x1 = x_rest − a cos(√k t) and never reaches the constraint when a < x_rest.
TEST(Simulator, SpringForceMatchesHarmonicClosedForm) {
  StandardForceParameters spring;
  spring.stiffness = 4.0;
  spring.rest_position = 2.0;
  HybridProblem p = FreeBallProblem(0.5, State(1.0, 0.0), 6.0);
  p.model = std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(spring), 0.5);
  SimulatorOptions o = TightOptions();
  o.output_dt = 0.05;
  const SimulationResult res = Simulator(o).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd());
  EXPECT_TRUE(res.arc.PlantImpactTimes().empty());
  for (const ArcSample& s : res.arc.samples) {
    EXPECT_NEAR(s.q(0), 2.0 - std::cos(2.0 * s.t), 1e-9) << "t = " << s.t;
    EXPECT_NEAR(s.v(0), 2.0 * std::sin(2.0 * s.t), 1e-9) << "t = " << s.t;
  }
}

}  // namespace
}  // namespace hytrack
