// Reference spreading and the hybrid PD against closed forms: the extended
// references of the paper's example are the parabolas of (15) continued, and between impacts
// the error to the tracked reference obeys the linear error dynamics ë = −k_p e − k_d ė.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

// The paper's example: G = 10, ε = 1/2, v = 5, period T = 3, impacts at 3, 6, …; the
// pre-impact velocity is −v/ε = −10, the post-impact flight decelerates by Gε² = 2.5.
constexpr double kG = 10.0, kEps = 0.5, kV = 5.0, kT = 3.0;

HybridProblem PaperProblem(const ControllerGains& gains, const ReferenceSpreadingOptions& options,
                           ReferenceSource source, const State& x0, double t_end = 8.0) {
  const PaperExample ex;
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.reference_source = source;
  p.law = std::make_shared<ReferenceSpreadingLaw>(gains, options, "reference-spreading");
  testing::SetR0(&p, ex.ReferenceStart());
  testing::SetX0(&p, x0);
  p.t_end = t_end;
  return p;
}

ControllerGains FastGains() {  // ë = −2e − 3ė: e(t) = A e^{−t} + B e^{−2t}
  return ControllerGains::OneDof(2.0, 3.0, ControllerGains::PaperP(), kEps);
}

// e(t) of ë = −2e − 3ė from e(t0) = (e1, e2): A + B = e1, −A − 2B = e2.
State ErrorAt(const State& e0, double dt) {
  const double B = -(e0(0) + e0(1));
  const double A = e0(0) - B;
  return State(A * std::exp(-dt) + B * std::exp(-2.0 * dt),
               -A * std::exp(-dt) - 2.0 * B * std::exp(-2.0 * dt));
}

// The flights of (15) around the impact at t_k: the one that ends there continued (free fall
// from (0, −v/ε)) and the next one run backwards (deceleration Gε² from (0, v)).
State AnteParabola(double tk, double t) {
  const double s = t - tk;
  return State(-kV / kEps * s - 0.5 * kG * s * s, -kV / kEps - kG * s);
}
State PostParabola(double tk, double t) {
  const double s = t - tk;
  return State(kV * s - 0.5 * kG * kEps * kEps * s * s, kV - kG * kEps * kEps * s);
}

TEST(ExtendedReference, AnalyticExtensionsAreTheContinuedParabolasOf15) {
  const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingOptions(),
                                       ReferenceSource::kClosedForm, State(0.0, 5.0), 30.0);
  ExtensionRequest request;
  request.source = ExtensionSource::kAnalytic;
  const auto e = BuildExtendedReference(p, SimulatorOptions(), request);
  EXPECT_DOUBLE_EQ(e->window(), 0.25 * kT);  // a quarter of the shortest interval
  ASSERT_EQ(e->NumImpacts(), 10);            // 3, 6, …, 30 (t_end + Δ covers 30)
  for (int k = 0; k < e->NumImpacts(); ++k) {
    const double tk = (k + 1) * kT;
    EXPECT_DOUBLE_EQ(e->ImpactTime(k), tk);
    for (double s = 0.0; s <= e->window() + 1e-12; s += e->window() / 37.0) {
      const ReferenceSample ante = e->Ante(k, tk + s);
      const ReferenceSample post = e->Post(k, tk - s);
      const State a = AnteParabola(tk, tk + s), b = PostParabola(tk, tk - s);
      EXPECT_NEAR(ante.q(0), a(0), 1e-12 * (1.0 + tk));
      EXPECT_NEAR(ante.v(0), a(1), 1e-12 * (1.0 + tk));
      EXPECT_NEAR(ante.a(0), -kG, 1e-10);
      EXPECT_NEAR(post.q(0), b(0), 1e-12 * (1.0 + tk));
      EXPECT_NEAR(post.v(0), b(1), 1e-12 * (1.0 + tk));
      EXPECT_NEAR(post.a(0), -kG * kEps * kEps, 1e-10);
    }
  }
}

TEST(ExtendedReference, IntegratedExtensionsAgreeWithTheClosedForm) {
  const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingOptions(),
                                       ReferenceSource::kIntegrated, State(0.0, 5.0), 30.0);
  ExtensionRequest request;
  request.source = ExtensionSource::kIntegrated;
  request.window = 0.5;
  const auto e = BuildExtendedReference(p, SimulatorOptions(), request);
  EXPECT_EQ(e->window(), 0.5);
  ASSERT_EQ(e->NumImpacts(), 10);
  for (int k = 0; k < e->NumImpacts(); ++k) {
    const double tk = (k + 1) * kT;
    EXPECT_NEAR(e->ImpactTime(k), tk, 1e-8);
    for (double s = 0.0; s <= 0.5; s += 0.05) {
      EXPECT_NEAR(e->Ante(k, tk + s).q(0), AnteParabola(tk, tk + s)(0), 1e-7);
      EXPECT_NEAR(e->Ante(k, tk + s).v(0), AnteParabola(tk, tk + s)(1), 1e-7);
      EXPECT_NEAR(e->Post(k, tk - s).q(0), PostParabola(tk, tk - s)(0), 1e-7);
      EXPECT_NEAR(e->Post(k, tk - s).v(0), PostParabola(tk, tk - s)(1), 1e-7);
    }
  }
}

// Law (12) is a linearised reference spreading: its cases b and c track −r/ε and −εr. On the
// paper's example the extended references differ from them by exactly −G(1 + ε)τ (ante, after
// t_k) and +εG(1 + ε)τ (post, before t_k) in velocity: a⁻ = −G, a⁺ = −Gε² (literature.md:
// G τ (1 + 1/ε) when both flights have r̈ = −G).
TEST(ExtendedReference, DiffersFromLaw12sLinearisationByTheFirstOrderTerm) {
  const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingOptions(),
                                       ReferenceSource::kClosedForm, State(0.0, kV), 30.0);
  const auto e = BuildExtendedReference(p, SimulatorOptions(), ExtensionRequest());
  const PaperReference r(BouncingBallParameters{});
  for (double tau : {0.0, 0.001, 0.1, 0.5, 0.75}) {
    const ReferenceSample a = e->Ante(0, kT + tau), b = e->Post(0, kT - tau);
    const State ante = State(a.q(0), a.v(0)) + r.Evaluate(kT + tau, 1) / kEps;
    const State post = State(b.q(0), b.v(0)) + kEps * r.Evaluate(kT - tau, 0);
    EXPECT_NEAR(ante(1), -kG * (1.0 + kEps) * tau, 1e-12);
    EXPECT_NEAR(ante(0), -0.5 * kG * (1.0 + kEps) * tau * tau, 1e-12);
    EXPECT_NEAR(post(1), kEps * kG * (1.0 + kEps) * tau, 1e-12);
    EXPECT_NEAR(post(0), -0.5 * kEps * kG * (1.0 + kEps) * tau * tau, 1e-12);
  }
}

TEST(ExtendedReference, RequestIsValidatedWithTheFieldNamed) {
  ExtensionRequest r;
  r.window_fraction = 0.7;
  std::string error;
  EXPECT_FALSE(r.IsValid(&error));
  EXPECT_NE(error.find("ExtensionRequest::window_fraction = 0.7"), std::string::npos) << error;
  ReferenceSpreadingOptions o;
  o.detection_delay = -0.1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("detection_delay = -0.1"), std::string::npos) << error;
}

// Started on the reference, the plant's impacts are the reference's: the law stays nominal,
// its input is the feedforward u_ff to rounding and the plant stays on the reference.
TEST(ReferenceSpreading, OnTheReferenceTheInputIsTheFeedforward) {
  for (ReferenceSource source : {ReferenceSource::kClosedForm, ReferenceSource::kIntegrated}) {
    const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingPreset("reference-spreading"),
                                         source, State(0.0, kV), 28.5);
    SimulatorOptions o;
    o.output_dt = 0.01;
    const SimulationResult res = Simulator(o).Simulate(p);
    ASSERT_TRUE(res.ReachedEnd()) << res.message;
    EXPECT_EQ(res.reference_jumps, 9);
    EXPECT_EQ(res.plant_jumps, 9);
    const PaperFeedforward ff(BouncingBallParameters{});
    const std::vector<double> impacts = res.arc.PlantImpactTimes();
    for (const ArcSample& s : res.arc.samples) {
      if (s.j_r != s.j_x) {
        // Between the two copies' impacts of one t_k, which the integrators locate apart by
        // rounding (a few 1e-12 s): one copy has jumped, the other not yet.
        double nearest = 1e300;
        for (double t : impacts) nearest = std::min(nearest, std::abs(s.t - t));
        EXPECT_LT(nearest, 1e-9) << "t = " << s.t;
        continue;
      }
      EXPECT_EQ(s.mode, ReferenceSpreadingLaw::kNominal) << "t = " << s.t;
      EXPECT_NEAR((testing::X(s) - testing::R(s)).norm(), 0.0, 1e-9) << "t = " << s.t;
      const double phase = std::fmod(s.t, kT);
      if (s.kind != SampleKind::kGrid || std::min(phase, kT - phase) < 1e-6 ||
          std::abs(phase - 2.0) < 1e-6) {
        continue;  // (14) switches at 3k and 3k + 2: a row there may carry either piece
      }
      const double u_ff = ff.Value(s.t, 0.0, 0.0, ff.Piece(s.t, ff.NextBreakpoint(s.t)));
      EXPECT_NEAR(s.u(0), u_ff, 1e-9 * kG) << "t = " << s.t;
    }
  }
}

// The plant lags the reference (e(0) = (δ, 0)): the law turns to the ante-impact reference at
// the reference's impact and back to the (post-impact) reference at the plant's own impact, not
// before. Between them e = x − ρ_ante continues the linear error dynamics from t = 0 unbroken,
// so the plant's impact time is the root of ρ_ante1(t) + e1(t).
TEST(ReferenceSpreading, ModeSwitchesOnThePlantsImpactAndFollowsTheErrorDynamics) {
  const double delta = 0.01;
  const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingPreset("hybrid-pd"),
                                       ReferenceSource::kClosedForm, State(delta, kV), 4.0);
  const SimulationResult res = Simulator(SimulatorOptions()).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  // The closed form: τ solves AnteParabola(3, τ)_1 + e1(τ) = 0 (Newton from 3).
  const State e0(delta, 0.0);
  double tau = kT;
  for (int i = 0; i < 50; ++i) {
    const double g = AnteParabola(kT, tau)(0) + ErrorAt(e0, tau)(0);
    const double dg = AnteParabola(kT, tau)(1) + ErrorAt(e0, tau)(1);
    tau -= g / dg;
  }
  ASSERT_GT(tau, kT);
  std::vector<HybridEvent> impacts;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kImpact) impacts.push_back(e);
    EXPECT_NE(e.kind, EventKind::kModeSwitch);  // no detection delay: switches only at impacts
  }
  ASSERT_EQ(impacts.size(), 2u);
  EXPECT_EQ(impacts[0].copy, EventCopy::kReference);
  EXPECT_NEAR(impacts[0].t, kT, 1e-12);
  EXPECT_EQ(impacts[0].mode_before, ReferenceSpreadingLaw::kNominal);
  EXPECT_EQ(impacts[0].mode_after, ReferenceSpreadingLaw::kAnte);
  EXPECT_EQ(impacts[1].copy, EventCopy::kPlant);
  EXPECT_NEAR(impacts[1].t, tau, 1e-9);
  EXPECT_EQ(impacts[1].mode_before, ReferenceSpreadingLaw::kAnte);
  EXPECT_EQ(impacts[1].mode_after, ReferenceSpreadingLaw::kNominal);
  const State x_pre = AnteParabola(kT, tau) + ErrorAt(e0, tau);
  EXPECT_NEAR(impacts[1].pre.v(0), x_pre(1), 1e-8);
  // After the plant's impact: e⁺ = x⁺ − r(τ) on the post-impact flight, decaying as the closed form.
  const State e_plus = State(0.0, -kEps * x_pre(1)) - PostParabola(kT, tau);
  // The jump of the error: e⁺ = −ε e⁻ + εG(1 + ε)(s²/2, s), s = τ − t_k, e⁻ = x⁻ − ρ_ante(τ)
  // (docs/theory/other-school.md): law (12)'s exact contraction −ε e⁻ plus the ε-scaled gap
  // between the ante-impact reference and −r/ε.
  const double s = tau - kT;
  const State e_minus = x_pre - AnteParabola(kT, tau);
  const State predicted = -kEps * e_minus + kEps * kG * (1.0 + kEps) * State(0.5 * s * s, s);
  const State e_event = testing::X(impacts[1].post) - testing::R(impacts[1].post);
  EXPECT_NEAR(e_event(0), predicted(0), 1e-9);
  EXPECT_NEAR(e_event(1), predicted(1), 1e-8);
  const ArcSample& end = res.arc.samples.back();
  const State e_end = testing::X(end) - testing::R(end);
  const State expected = ErrorAt(e_plus, end.t - tau);
  EXPECT_NEAR(e_end(0), expected(0), 1e-8);
  EXPECT_NEAR(e_end(1), expected(1), 1e-8);
}

// The plant leads (e(0) = (0, −0.5), by about 2.4 ms at t = 3): its impact comes first, in the window before t = 3; with
// a detection delay d the law tracks the pre-impact reference until τ + d, then the post-impact
// one run backwards, until the reference's impact at t = 3 ends the difference.
TEST(ReferenceSpreading, DelayedDetectionSwitchesAtTheDetectionTime) {
  ReferenceSpreadingOptions options = ReferenceSpreadingPreset("hybrid-pd");
  options.detection_delay = 0.0005;
  const HybridProblem p = PaperProblem(FastGains(), options, ReferenceSource::kClosedForm,
                                       State(0.0, kV - 0.5), 4.0);
  const SimulationResult res = Simulator(SimulatorOptions()).Simulate(p);
  ASSERT_TRUE(res.ReachedEnd()) << res.message;
  std::vector<HybridEvent> log;
  for (const HybridEvent& e : res.arc.events) {
    if (e.kind == EventKind::kImpact || e.kind == EventKind::kModeSwitch) log.push_back(e);
  }
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].kind, EventKind::kImpact);
  EXPECT_EQ(log[0].copy, EventCopy::kPlant);
  EXPECT_LT(log[0].t, kT);
  EXPECT_EQ(log[0].mode_after, ReferenceSpreadingLaw::kNominal);  // not detected yet
  EXPECT_EQ(log[1].kind, EventKind::kModeSwitch);
  EXPECT_DOUBLE_EQ(log[1].t, log[0].t + 0.0005);
  EXPECT_EQ(log[1].mode_after, ReferenceSpreadingLaw::kPost);
  EXPECT_EQ(log[2].kind, EventKind::kImpact);
  EXPECT_EQ(log[2].copy, EventCopy::kReference);
  EXPECT_EQ(log[2].mode_before, ReferenceSpreadingLaw::kPost);
  EXPECT_EQ(log[2].mode_after, ReferenceSpreadingLaw::kNominal);
  // From the detection on e = x − ρ_post obeys the error dynamics, and ρ_post(3) = r(3⁺): the
  // state just after the reference's impact is the closed form's.
  const double t_det = log[1].t;
  const State e_det = State(log[1].post.q(0), log[1].post.v(0)) - PostParabola(kT, t_det);
  const State e3 = ErrorAt(e_det, kT - t_det);
  const State x3 = PostParabola(kT, kT) + e3;
  EXPECT_NEAR(log[2].post.q(0), x3(0), 1e-9);
  EXPECT_NEAR(log[2].post.v(0), x3(1), 1e-8);
}

// The interim mode (reference spreading's preset): between the reference's impact and the
// plant's the law keeps the ante-impact feedforward with position feedback only.
TEST(ReferenceSpreading, InterimModeDropsTheVelocityFeedback) {
  const ReferenceSpreadingLaw law(FastGains(), ReferenceSpreadingPreset("reference-spreading"));
  const HybridProblem p = PaperProblem(FastGains(), ReferenceSpreadingOptions(),
                                       ReferenceSource::kClosedForm, State(0.0, kV), 30.0);
  const auto extended = BuildExtendedReference(p, SimulatorOptions(), ExtensionRequest());
  ImpactHistory h;
  h.extended_reference = extended.get();
  h.reference_jumps = 1;  // the reference has jumped at t = 3, the plant not yet
  const double t = 3.1;
  EXPECT_EQ(law.HistoryMode(t, h), ReferenceSpreadingLaw::kInterimReference);
  EXPECT_EQ(law.NextHistoryTime(t, h), kT + extended->window());
  EXPECT_EQ(law.HistoryMode(kT + extended->window(), h), ReferenceSpreadingLaw::kNominal);
  // At x = (0.2, −3) under f = −G (h = G): u = ρ̈_ante − k_p (x1 − ρ1) + h = −G − 2 (x1 − ρ1) + G.
  const State x(0.2, -3.0);
  const State rho = AnteParabola(kT, t);
  const auto plant = PaperExample().MakePlant();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1), q = testing::Vec1(x(0)), v = testing::Vec1(x(1));
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd bias = testing::Vec1(kG);
  const LawInput in(t, zero, zero, zero, q, v, M, bias, *plant, h);
  Eigen::VectorXd u(1);
  law.Control(in, ReferenceSpreadingLaw::kInterimReference, u);
  EXPECT_NEAR(u(0), -kG - 2.0 * (x(0) - rho(0)) + kG, 1e-12);
  h.AddPlantImpact(3.05);
  EXPECT_EQ(law.HistoryMode(t, h), ReferenceSpreadingLaw::kNominal);
}

TEST(ReferenceSpreading, ScenarioOptionsAreReadAndCheckedWithTheKeyNamed) {
  const std::string yaml =
      "controllers:\n"
      "  - name: hybrid-pd\n"
      "    detection_delay: 0.01\n"
      "    window_fraction: 0.1\n"
      "  - name: reference-spreading\n"
      "    interim: false\n";
  const Scenario s = ScenarioDocument::FromText(yaml, "rs.yaml").Build();
  ASSERT_EQ(s.controllers.size(), 2u);
  ASSERT_TRUE(s.controllers[0].spreading.has_value());
  EXPECT_EQ(s.controllers[0].spreading->detection_delay, 0.01);
  EXPECT_EQ(s.controllers[0].spreading->extension.window_fraction, 0.1);
  EXPECT_FALSE(s.controllers[0].spreading->interim);
  EXPECT_FALSE(s.controllers[1].spreading->interim);
  try {
    ScenarioDocument::FromText("controllers:\n  - name: hybrid-pd\n    window_fraction: 0.8\n", "bad.yaml").Build();
    FAIL() << "window_fraction 0.8 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3: controllers[0].window_fraction = 0.8"), std::string::npos)
        << e.what();
  }
  try {
    ScenarioDocument::FromText("controllers:\n  - name: pd\n    detection_delay: 0.1\n", "pd.yaml").Build();
    FAIL() << "detection_delay accepted for pd";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("detection_delay"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hytrack
