// Tests of IntegrationMethod::kAffine (AffineFlowIntegrator) against closed forms, against a
// tight CVODE run on the paper's example, and of its applicability checks.

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/lyapunov.h"
#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/callable_force.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using testing::BangBangLaw;
using testing::RelayLaw;
using testing::ZeroLaw;

constexpr double kG = 10.0;
constexpr double kPi = 3.14159265358979323846;

SimulatorOptions Affine(double output_dt = 0.0) {
  SimulatorOptions o;
  o.method = IntegrationMethod::kAffine;
  o.output_dt = output_dt;
  return o;
}

// The plant alone under `force` and u = 0.
HybridProblem FreePlant(std::shared_ptr<const Force> force, double eps, State x0, double t_end) {
  return testing::OneDofProblem(std::make_shared<OneDofPlant>(std::move(force), eps), std::make_shared<ZeroLaw>(), x0,
                                t_end);
}

std::shared_ptr<const Force> Gravity() {
  return std::make_shared<StandardForce>(StandardForce::Gravity(kG));
}

// A ball dropped from h: impacts at t1 = sqrt(2h/G), then 2 ε^k v1 / G apart, with speeds
// ε^k v1. The exact flow gets them to rounding, three orders below CVODE at rtol = 1e-12.
TEST(AffineFlow, FreeBallImpactTimesToRounding) {
  const double eps = 0.8, h = 1.0;
  const SimulationResult res = Simulator(Affine()).Simulate(FreePlant(Gravity(), eps, State(h, 0.0), 3.0));
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const double v1 = std::sqrt(2.0 * kG * h);
  double t_expected = std::sqrt(2.0 * h / kG), speed = v1;
  int k = 0;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind != EventKind::kImpact) continue;
    ASSERT_EQ(e.copy, EventCopy::kPlant);
    EXPECT_NEAR(e.t, t_expected, 1e-13) << "impact " << k;
    EXPECT_NEAR(e.pre.v(0), -speed, 1e-12) << "impact " << k;
    EXPECT_NEAR(e.post.v(0), eps * speed, 1e-12) << "impact " << k;
    speed *= eps;
    t_expected += 2.0 * speed / kG;
    ++k;
  }
  EXPECT_GE(k, 4);
  EXPECT_GT(t_expected, 3.0);
}

// Dense output: free fall on a 0.01 s grid equals h − G t²/2 to rounding.
TEST(AffineFlow, FreeFallOnTheGrid) {
  const double h = 2.0;
  const SimulationResult res = Simulator(Affine(0.01)).Simulate(FreePlant(Gravity(), 0.5, State(h, 0.0), 0.6));
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  int rows = 0;
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid) continue;
    ++rows;
    EXPECT_NEAR(s.q(0), h - 0.5 * kG * s.t * s.t, 1e-14) << "t = " << s.t;
    EXPECT_NEAR(s.v(0), -kG * s.t, 1e-13) << "t = " << s.t;
  }
  EXPECT_EQ(rows, 61);
}

// Zeno: launched at v0 from the ground, the impacts accumulate at t∞ = 2 v0 / (G (1 − ε)).
TEST(AffineFlow, ZenoAccumulationTimeMatchesClosedForm) {
  for (double eps : {0.5, 0.8}) {
    const double v0 = 3.0;
    const SimulationResult res = Simulator(Affine()).Simulate(FreePlant(Gravity(), eps, State(0.0, v0), 10.0));
    ASSERT_TRUE(res.ReachedEnd()) << res.message;
    const auto intervals = res.arc.StickingIntervals();
    ASSERT_EQ(intervals.size(), 1u) << "eps = " << eps;
    EXPECT_NEAR(intervals[0].start, 2.0 * v0 / (kG * (1.0 - eps)), 1e-12) << "eps = " << eps;
    EXPECT_NEAR(res.arc.samples.back().lambda, kG, 1e-12);
  }
}

// A spring f = −k (x1 − x_rest), ω = √k, from the rest position moving down at a ω: the
// oscillation x1 = x_rest − a sin(ωt) (a > x_rest) first reaches the constraint at
// ω t1 = asin(x_rest / a) with speed u1 = a ω cos(ω t1). After an impact the flight
// x1 = x_rest (1 − cos ωτ) + (u/ω) sin ωτ, u = ε·(impact speed), returns to 0 at
// ωτ = 2π − 2 atan(u / (ω x_rest)) with speed u (energy is conserved in flight). The spring
// pushes up at x1 = 0, so the impacts never accumulate.
TEST(AffineFlow, SpringImpactsMatchClosedForm) {
  StandardForceParameters spring;
  spring.stiffness = 4.0;
  spring.rest_position = 1.0;
  const double omega = 2.0, a = 3.0, eps = 0.7;
  const HybridProblem p =
      FreePlant(std::make_shared<StandardForce>(spring), eps, State(1.0, -a * omega), 15.0);
  const SimulationResult res = Simulator(Affine()).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const std::vector<double> impacts = res.arc.PlantImpactTimes();
  ASSERT_GE(impacts.size(), 4u);
  double t = std::asin(1.0 / a) / omega;
  double u = a * omega * std::cos(std::asin(1.0 / a));
  for (size_t k = 0; k < impacts.size(); ++k) {
    EXPECT_NEAR(impacts[k], t, 1e-12) << "impact " << k;
    u *= eps;
    t += (2.0 * kPi - 2.0 * std::atan(u / (omega * spring.rest_position))) / omega;
  }
  EXPECT_GT(t, 15.0);  // no impact is missing at the end
}

// Bang-bang u = +1 below x1 = 1 and −1 above, f = 0, from (0.5, 0): switches at 1, 3, 5, 7.
TEST(AffineFlow, SwitchingRootsToRounding) {
  HybridProblem p = FreePlant(std::make_shared<StandardForce>(StandardForceParameters{}), 0.5, State(0.5, 0.0), 8.0);
  p.law = std::make_shared<BangBangLaw>(1.0, -1.0, +1.0);
  const SimulationResult res = Simulator(Affine(0.1)).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  std::vector<double> switches;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kModeSwitch) switches.push_back(e.t);
  }
  ASSERT_EQ(switches.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(switches[k], 1.0 + 2.0 * k, 1e-13);
}

// The paper's PD law: between impacts e = x − r obeys ë + k_d ė + k_p e = 0 (both copies feel
// f = −G, and the law passes r's feedforward to x, so the breakpoint of (14) at t = 2 does not
// show), so from e(0) = (2, 5) with k_p = 0.2, k_d = 0.4,
// e1(t) = e^{−0.2t} (2 cos 0.4t + ((5 + 0.2·2)/0.4) sin 0.4t) until the first impact.
TEST(AffineFlow, PdErrorDynamicsBetweenImpactsMatchClosedForm) {
  Scenario scenario = Scenario::Paper();
  HybridProblem p = scenario.MakeProblem(scenario.SpecFor("pd"));
  const SimulationResult res = Simulator(Affine(0.05)).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  double first_event = p.t_end;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kImpact) first_event = std::min(first_event, e.t);
  }
  ASSERT_GT(first_event, 2.9);
  int rows = 0;
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid || s.t >= first_event) continue;
    const double decay = std::exp(-0.2 * s.t);
    const double c = std::cos(0.4 * s.t), sn = std::sin(0.4 * s.t);
    const double b = (5.0 + 0.2 * 2.0) / 0.4;
    const double e1 = decay * (2.0 * c + b * sn);
    const double e2 = -0.2 * e1 + decay * (-0.8 * sn + 0.4 * b * c);
    EXPECT_NEAR(s.q(0) - s.r_q(0), e1, 1e-13) << "t = " << s.t;
    EXPECT_NEAR(s.v(0) - s.r_v(0), e2, 1e-13) << "t = " << s.t;
    ++rows;
  }
  EXPECT_GE(rows, 50);
}

// The paper's example over 30 s: the integrated reference impacts at 3k (15) to rounding, and
// every law's plant impacts agree with CVODE Adams at rtol = atol = 1e-13 to within the latter's
// own error (which grows for PD's ill-conditioned small bounces before the accumulation).
TEST(AffineFlow, PaperScenarioMatchesTightCvode) {
  Scenario scenario = Scenario::Paper();
  SimulatorOptions tight;
  tight.rtol = tight.atol = 1e-13;
  for (const std::string law : {"pd", "ideal", "dissipative"}) {
    const HybridProblem p = scenario.MakeProblem(scenario.SpecFor(law));
    const SimulationResult exact = Simulator(Affine()).Simulate(p);
    const SimulationResult cvode = Simulator(tight).Simulate(p);
    ASSERT_TRUE(exact.ReachedEnd()) << law << ": " << exact.message;
    ASSERT_TRUE(cvode.ReachedEnd()) << law << ": " << cvode.message;
    EXPECT_LT(exact.reference_impact_drift, 1e-13) << law;
    const std::vector<double> a = exact.arc.PlantImpactTimes(), b = cvode.arc.PlantImpactTimes();
    ASSERT_EQ(a.size(), b.size()) << law;
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k], b[k], law == "pd" ? 1e-9 : 1e-11) << law << " impact " << k;
    }
    EXPECT_EQ(exact.arc.Count(EventKind::kModeSwitch), cvode.arc.Count(EventKind::kModeSwitch)) << law;
    EXPECT_EQ(exact.arc.StickingIntervals().size(), cvode.arc.StickingIntervals().size()) << law;
  }
}

// Applicability: what is not affine is named before any run.
TEST(AffineFlow, RefusesModelsThatAreNotAffine) {
  auto message = [](const HybridProblem& p) {
    try {
      Simulator(Affine()).Simulate(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  HybridProblem analytic = Scenario::Paper().MakeProblem(Scenario::Paper().SpecFor("dissipative"));
  analytic.reference_source = ReferenceSource::kClosedForm;
  EXPECT_NE(message(analytic).find("reference is analytic"), std::string::npos) << message(analytic);

  StandardForceParameters harmonic;
  harmonic.constant = -kG;
  harmonic.amplitude = 1.0;
  harmonic.frequency = 2.0;
  const HybridProblem forced = FreePlant(std::make_shared<StandardForce>(harmonic), 0.5, State(1.0, 0.0), 1.0);
  EXPECT_NE(message(forced).find("the model is affine and time-invariant between events; here the model 'plant"), std::string::npos) << message(forced);

  const HybridProblem callable = FreePlant(std::make_shared<CallableForce>([](double, double, double) { return -kG; }), 0.5, State(1.0, 0.0), 1.0);
  EXPECT_NE(message(callable).find("method = affine"), std::string::npos) << message(callable);
}

// A force that declares itself affine but is not: the integrator's own check ends the run
// with a solver failure that says so, keeping the arc up to there.
class MislabelledForce final : public Force {
 public:
  explicit MislabelledForce(bool time_dependent) : time_dependent_(time_dependent) {}
  double Value(double t, double x1, double, int) const override {
    return time_dependent_ ? -kG + t : -kG - x1 * x1;
  }
  bool IsAffine() const override { return true; }
  std::string Describe() const override { return "mislabelled"; }

 private:
  bool time_dependent_;
};

TEST(AffineFlow, DetectsAMislabelledForce) {
  for (bool time_dependent : {false, true}) {
    const SimulationResult res = Simulator(Affine()).Simulate(
        FreePlant(std::make_shared<MislabelledForce>(time_dependent), 0.5, State(1.0, 0.0), 1.0));
    EXPECT_EQ(res.status, SimulationStatus::kSolverFailure);
    EXPECT_NE(res.message.find(time_dependent ? "constant in time" : "affine in the state"), std::string::npos)
        << res.message;
    EXPECT_EQ(res.end_time, 0.0);
    EXPECT_FALSE(res.arc.samples.empty());
  }
}

// u = −1 when x2 ≥ 0 and +1 when x2 < 0 slides on x2 = 0 from t = 0.5: switches pile up.
TEST(AffineFlow, ChatteringIsDetected) {
  HybridProblem p = FreePlant(std::make_shared<StandardForce>(StandardForceParameters{}), 0.5, State(1.0, 0.5), 2.0);
  p.law = std::make_shared<BangBangLaw>(0.0, -1.0, +1.0, /*on_velocity=*/true);
  const SimulationResult res = Simulator(Affine()).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kChattering) << res.message;
  EXPECT_NEAR(res.end_time, 0.5, 1e-12);
}

// Law (12) on the paper's example from x(0) = (1, −1): after its second impact the plant meets
// the surface s = V_c − V_a = 0 with r2 < 0 where both cases push s towards zero, a sliding
// motion. With switching = stop the run ends there (status chattering); the test checks that
// definition at the end state from (11) and (12): |s| at rounding level, ṡ < 0 along case a and ṡ > 0 along case
// c, with ṡ = 2 e_cᵀP(ẋ/ε + ṙ) − 2 e_aᵀP(ẋ − ṙ), e_c = x/ε + r, e_a = x − r. Before the ±DBL_MIN
// rule for switching functions at exactly zero, CVODE reported a switch at s = 0, missed the
// crossing straight back and ran on in case a (to a sticking plant). With switching = filippov
// (the default) the run slides on from that point (a|c) and reaches its end.
TEST(AffineFlow, SlidingOnASwitchingSurfaceOfLawTwelveUnderBothIntegrators) {
  Scenario scenario = Scenario::Paper();
  testing::SetX0(&scenario, State(1.0, -1.0));
  const ControllerGains gains = scenario.controllers.front().gains;
  const HybridProblem p = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  const TrackingLaw& law = *p.law;
  const double eps = gains.restitution;
  SimulatorOptions adams;
  adams.output_dt = 0.0;
  adams.switching = SwitchingRule::kStop;
  SimulatorOptions affine = Affine();
  affine.switching = SwitchingRule::kStop;
  for (const SimulatorOptions& o : {adams, affine}) {
    const SimulationResult res = Simulator(o).Simulate(p);
    ASSERT_EQ(res.status, SimulationStatus::kChattering) << ToString(o.method) << ": " << res.message;
    EXPECT_NE(res.message.find("sliding motion begins"), std::string::npos) << res.message;
    // Filippov's rule slides from the same point and reaches the end.
    SimulatorOptions filippov = o;
    filippov.switching = SwitchingRule::kFilippov;
    const SimulationResult slid = Simulator(filippov).Simulate(p);
    ASSERT_TRUE(slid.ReachedEnd()) << ToString(o.method) << ": " << slid.message;
    const std::vector<SlidingInterval> intervals = slid.arc.SlidingIntervals();
    ASSERT_FALSE(intervals.empty()) << ToString(o.method);
    EXPECT_NEAR(intervals.front().start, res.end_time, 1e-9) << ToString(o.method);
    EXPECT_EQ(intervals.front().mode_positive, DissipativeTrackingLaw::kModeA);
    EXPECT_EQ(intervals.front().mode_negative, DissipativeTrackingLaw::kModeC);
    const double t = res.end_time;
    const State r = testing::R(res.arc.samples.back()), x = testing::X(res.arc.samples.back());
    ASSERT_LT(r(1), 0.0) << ToString(o.method);  // the watched surface is V_c = V_a
    const Eigen::Matrix2d P = gains.P;
    const double va = LyapunovA(r, x, P), vc = LyapunovC(r, x, P, eps);
    EXPECT_LT(std::abs(vc - va), 1e-9 * va) << ToString(o.method);
    // f = −G at both copies; u_ff of (14) on the piece just after t.
    const auto& reference = dynamic_cast<const OneDofReference&>(*p.reference);
    const double f_r = -kG, f_x = -kG;
    const double u_ff = reference.FeedforwardValue(t, reference.Piece(t, t + 1e-6));
    const State r_dot(r(1), f_r + u_ff);
    const Eigen::VectorXd rq = testing::Vec1(r(0)), rv = testing::Vec1(r(1)), ra = testing::Vec1(f_r + u_ff);
    const Eigen::VectorXd q = testing::Vec1(x(0)), v = testing::Vec1(x(1)), h = testing::Vec1(-f_x);
    const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(1, 1);
    const ImpactHistory history;
    auto s_dot = [&](int mode) {
      Eigen::VectorXd u(1);
      law.Control(LawInput(t, rq, rv, ra, q, v, M, h, *p.model, history), mode, u);
      const State x_dot(x(1), f_x + u(0));
      const State ec = x / eps + r, ea = x - r;
      return 2.0 * ec.dot(P * (x_dot / eps + r_dot)) - 2.0 * ea.dot(P * (x_dot - r_dot));
    };
    EXPECT_LT(s_dot(DissipativeTrackingLaw::kModeA), 0.0) << ToString(o.method);
    EXPECT_GT(s_dot(DissipativeTrackingLaw::kModeC), 0.0) << ToString(o.method);
  }
}

// A root within 64 ulp after a breakpoint is taken with it (SegmentIntegrator::SetStopWindow),
// without re-phasing either copy: (14)'s breakpoints are logged at their own times k·T and
// k·T + 2, and the integrated reference's impacts stay within rounding of k·T over 1000 s. (A
// version that reported such a root at the breakpoint with the state where it crossed let the
// reference run ahead by up to the window every period: 1.3e-11 s by t = 891.)
TEST(AffineFlow, RootsMergedWithABreakpointKeepBothCopiesInPhase) {
  Scenario scenario = Scenario::Paper();
  scenario.t_end = 1000.0;
  const HybridProblem p = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  const SimulationResult res = Simulator(Affine()).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  int breakpoints = 0, reference_impacts = 0;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kBreakpoint) {
      ++breakpoints;
      const double tau = std::fmod(e.t, 3.0);
      EXPECT_TRUE(std::abs(tau) < 1e-12 || std::abs(tau - 2.0) < 1e-12 || std::abs(tau - 3.0) < 1e-12)
          << "breakpoint at " << e.t;
      EXPECT_EQ(e.t, p.reference->NextBreakpoint(e.t - 0.5)) << "breakpoint at " << e.t;
    } else if (e.kind == EventKind::kImpact && e.copy != EventCopy::kPlant) {
      ++reference_impacts;
      EXPECT_NEAR(e.t, 3.0 * std::round(e.t / 3.0), 1e-12) << "reference impact " << reference_impacts;
    }
  }
  // T = 3: impacts at 3k for k = 1 … 333; breakpoints at 3k (k = 1 … 333) and 3k + 2
  // (k = 0 … 332), none at t_end = 1000.
  EXPECT_EQ(reference_impacts, 333);
  EXPECT_EQ(breakpoints, 666);
  // A period has the apex breakpoint, the reference's and the plant's impacts, and the (12)
  // switches that coincide with them; the reference's landing an ulp after k·T added a restart of
  // its own (4 per period, 1 333 here, before the merge). Merged, fewer than 3 per period remain.
  EXPECT_LT(res.stats.restarts, 3 * reference_impacts);
}

// Under method affine the reference copy stays on its exact flow through a sliding motion (the
// sliding field's series carries r like the affine segments do; ReferenceFlow when CVODE has to):
// its impacts stay on (14)'s period k·T = 3k to rounding after the sliding motion, where CVODE's
// own r (error ~rtol) drifted ~3.5× per period, to 5e-7 s by t = 30 and d_eps(30) 11 % off on
// this run. The run agrees with the closed-form reference (15) under Adams at 1e-13, which has no
// such drift.
TEST(AffineFlow, TheReferenceStaysExactAcrossASlidingMotion) {
  Scenario scenario = Scenario::Paper();
  testing::SetX0(&scenario, State(2.6666666666666665, -3.4615384615384617));
  HybridProblem p = scenario.MakeProblem(scenario.SpecFor("ideal"));
  p.t_end = 29.5;  // between impacts: the reference's impact at 10 T = 30 is not a rounding call
  const SimulationResult res = Simulator(Affine()).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  ASSERT_FALSE(res.arc.SlidingIntervals().empty());
  int k = 0;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind != EventKind::kImpact || e.copy == EventCopy::kPlant) continue;
    ++k;
    EXPECT_NEAR(e.t, 3.0 * k, 64.0 * 2.2e-16 * 3.0 * k) << "reference impact " << k;
  }
  EXPECT_EQ(k, 9);
  SimulatorOptions tight;
  tight.output_dt = 0.0;
  tight.rtol = tight.atol = 1e-13;
  HybridProblem analytic = p;
  analytic.reference_source = ReferenceSource::kClosedForm;
  ASSERT_TRUE(analytic.reference->HasClosedForm());
  const SimulationResult closed_form = Simulator(tight).Simulate(analytic);
  ASSERT_TRUE(closed_form.ReachedEnd()) << closed_form.message;
  const State e_affine = testing::X(res.arc.samples.back()) - testing::R(res.arc.samples.back());
  const State e_closed = testing::X(closed_form.arc.samples.back()) - testing::R(closed_form.arc.samples.back());
  EXPECT_NEAR(e_affine(0), e_closed(0), 1e-10);
  EXPECT_NEAR(e_affine(1), e_closed(1), 1e-9);
  EXPECT_EQ(res.arc.PlantImpactTimes().size(), closed_form.arc.PlantImpactTimes().size());
}

// Sticking and lift-off under the PD law: the plant at rest on the constraint under f = −G, a
// reference launched from r(0) = (0, 5) with u_ff = 0, k_p = 100, k_d = 1. At x = 0,
// f + u = f_r + k_p r1 + k_d r2 = −10 + 100 (5t − 5t²) + (5 − 10t) = −5 + 490 t − 500 t², which
// is negative at t = 0 (stuck, λ = 5 − 490 t + 500 t² by (2)) and turns positive at
// t_l = (490 − √230100) / 1000: lift-off. Both integrators, to their accuracy.
TEST(AffineFlow, StickAndLiftOffUnderPdMatchClosedForm) {
  HybridProblem p = FreePlant(Gravity(), 0.5, State(0.0, 0.0), 0.5);
  p.reference = std::make_shared<OneDofReference>(nullptr, nullptr, Gravity());  // u_ff = 0
  p.law = std::make_shared<ComputedTorquePd>(ControllerGains::OneDof(100.0, 1.0, ControllerGains::PaperP(), 0.5));
  testing::SetR0(&p, State(0.0, 5.0));
  const double t_lift = (490.0 - std::sqrt(230100.0)) / 1000.0;
  SimulatorOptions adams;
  adams.output_dt = 0.001;
  for (const SimulatorOptions& o : {adams, Affine(0.001)}) {
    const SimulationResult res = Simulator(o).Simulate(p);
    ASSERT_TRUE(res.ReachedEnd()) << ToString(o.method) << ": " << res.message;
    const auto intervals = res.arc.StickingIntervals();
    ASSERT_EQ(intervals.size(), 1u) << ToString(o.method);
    EXPECT_EQ(intervals[0].start, 0.0);
    const double tolerance = o.method == IntegrationMethod::kAffine ? 1e-13 : 1e-9;
    EXPECT_NEAR(intervals[0].end, t_lift, tolerance) << ToString(o.method);
    for (const ArcSample& s : res.arc.samples) {
      if (s.kind != SampleKind::kGrid || s.t >= t_lift) continue;
      EXPECT_NEAR(s.lambda, 5.0 - 490.0 * s.t + 500.0 * s.t * s.t, 100 * tolerance)
          << ToString(o.method) << " t = " << s.t;
    }
  }
}

HybridProblem RelayPlant(std::shared_ptr<const TrackingLaw> controller, State x0) {
  StandardForceParameters f;
  f.constant = 1.5;
  HybridProblem p = FreePlant(std::make_shared<StandardForce>(f), 0.5, x0, 3.0);
  p.law = std::move(controller);
  return p;
}

// The relay of Sliding.RelayEntryAndExitMatchClosedForm (ẍ = 3/2 + u, u = ∓1 on
// s = (x1 − 5) + x2): the sliding motion e = φ e^{−(t − t_e)}, t_e = 3 − √5, until α = 1 at
// t_e + ln 2φ. Under method affine the sliding field's series carries it to rounding, where CVODE
// (which method affine used for sliding segments before) is at its tolerance: entry and exit
// times, the grid rows and Utkin's u_eq to 1e-13, in a few steps.
TEST(AffineFlow, ASlidingMotionFollowsItsSeriesToRounding) {
  const double L = 5.0;
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const double t_enter = 3.0 - std::sqrt(5.0), t_exit = t_enter + std::log(2.0 * phi);
  const SimulationResult res =
      Simulator(Affine(0.01)).Simulate(RelayPlant(std::make_shared<RelayLaw>(L, 1.0), State(L + 3.0, -2.0)));
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const std::vector<SlidingInterval> sliding = res.arc.SlidingIntervals();
  ASSERT_EQ(sliding.size(), 1u);
  EXPECT_NEAR(sliding[0].start, t_enter, 1e-14);
  EXPECT_NEAR(sliding[0].end, t_exit, 1e-13);
  int checked = 0;
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid || !s.sliding()) continue;
    const double e = phi * std::exp(-(s.t - t_enter));
    EXPECT_NEAR(s.q(0) - L, e, 1e-13) << "t = " << s.t;
    EXPECT_NEAR(s.v(0), -e, 1e-13) << "t = " << s.t;
    EXPECT_NEAR(s.u(0), e - 1.5, 1e-13) << "t = " << s.t;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// A surface the series cannot carry, the relay's with s = e + x2 + e³/10 (e = x1 − L; its fields
// are affine, u = ∓U, so method affine runs it): the sliding segment falls back to CVODE (the
// run's tolerances). On the surface ė = −e (1 + e²/10), so e²/(1 + e²/10) = C e^{−2(t − t_s)}
// from where it entered.
TEST(AffineFlow, ASlidingFieldWithoutItsSeriesFallsBackToCvode) {
  const double L = 5.0;
  SimulatorOptions o = Affine(0.01);
  o.rtol = o.atol = 1e-12;
  const SimulationResult res =
      Simulator(o).Simulate(RelayPlant(std::make_shared<RelayLaw>(L, 1.0, 0.1), State(L + 3.0, -2.0)));
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  const std::vector<SlidingInterval> sliding = res.arc.SlidingIntervals();
  ASSERT_EQ(sliding.size(), 1u);
  const HybridEvent* entry = nullptr;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kSlidingStart) entry = &e;
  }
  ASSERT_NE(entry, nullptr);
  const double e_s = entry->post.q(0) - L;
  const double c = e_s * e_s / (1.0 + 0.1 * e_s * e_s);
  int checked = 0;
  for (const ArcSample& s : res.arc.samples) {
    if (s.kind != SampleKind::kGrid || !s.sliding()) continue;
    const double q = c * std::exp(-2.0 * (s.t - entry->t));
    EXPECT_NEAR(s.q(0) - L, std::sqrt(q / (1.0 - 0.1 * q)), 1e-9) << "t = " << s.t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// The relay's sliding field at the integrator itself: y = (x1, x2), F± = (x2, c ∓ U),
// s = e + x2 + cubic e³ with e = x1 − L, and rhs Filippov's F₋ + α (F₊ − F₋) with k = 10. From
// the surface at e = φ (ṡ₊ = 1/2 − φ < 0 < 5/2 − φ = ṡ₋) the motion is e = φ e^{−t} until
// α = 1 at t = ln 2φ ≈ 1.17: at the stop t = 1 the series gives it to rounding. A cubic surface is
// refused at the restart (Ready() false, the Step's error names it), which is where SimulationRun
// takes CVODE instead.
struct RelaySlidingSystem {
  static constexpr double kL = 5.0, kC = 1.5, kU = 1.0, kK = 10.0;
  double cubic = 0.0;
  double Surface(const double* y) const {
    const double e = y[0] - kL;
    return e + y[1] + cubic * e * e * e;
  }
  static int Side(double, const double* y, int side, double* f, void*) {
    f[0] = y[1];
    f[1] = kC - side * kU;
    return 0;
  }
  static int Rhs(double t, const double* y, double* f, void* data) {
    const auto& self = *static_cast<const RelaySlidingSystem*>(data);
    double fp[2], fm[2];
    Side(t, y, +1, fp, data);
    Side(t, y, -1, fm, data);
    const double e = y[0] - kL, grad0 = 1.0 + 3.0 * self.cubic * e * e;
    const double rate_plus = grad0 * fp[0] + fp[1], rate_minus = grad0 * fm[0] + fm[1];
    const double alpha = (-kK * self.Surface(y) - rate_minus) / (rate_plus - rate_minus);
    for (int i = 0; i < 2; ++i) f[i] = fm[i] + alpha * (fp[i] - fm[i]);
    return 0;
  }
  static int SurfaceOf(double, const double* y, double* s, void* data) {
    *s = static_cast<const RelaySlidingSystem*>(data)->Surface(y);
    return 0;
  }
  static int Roots(double, const double* y, double* g, void*) {
    g[0] = y[0];  // x1 > 0 throughout: no root
    return 0;
  }
};

TEST(AffineFlow, TheSlidingSeriesFollowsTheClosedFormAndRefusesASurfaceThatIsNotQuadratic) {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  for (const double cubic : {0.0, 0.1}) {
    RelaySlidingSystem data;
    data.cubic = cubic;
    SegmentSystem system;
    system.size = 2;
    system.rhs = &RelaySlidingSystem::Rhs;
    system.roots = &RelaySlidingSystem::Roots;
    system.data = &data;
    system.root_directions = {-1};
    system.side_rhs = &RelaySlidingSystem::Side;
    system.surface = &RelaySlidingSystem::SurfaceOf;
    system.sliding_stabilization = RelaySlidingSystem::kK;
    BasicAffineFlowIntegrator<4> integrator(system, Affine());
    double t = 0.0, y[2] = {RelaySlidingSystem::kL + phi, -phi};
    integrator.Restart(t, y, 1.0);
    if (cubic != 0.0) {
      EXPECT_FALSE(integrator.Ready());
      EXPECT_LT(integrator.Step(&t, y), 0);
      EXPECT_NE(integrator.LastError().find("s is not quadratic"), std::string::npos) << integrator.LastError();
      continue;
    }
    ASSERT_TRUE(integrator.Ready()) << integrator.LastError();
    int flag = kStepTaken;
    while (flag == kStepTaken) flag = integrator.Step(&t, y);
    ASSERT_EQ(flag, kStepStop) << integrator.LastError();
    EXPECT_EQ(t, 1.0);
    const double e = phi * std::exp(-1.0);
    EXPECT_NEAR(y[0] - RelaySlidingSystem::kL, e, 1e-14);
    EXPECT_NEAR(y[1], -e, 1e-14);
  }
}

}  // namespace
}  // namespace hytrack
