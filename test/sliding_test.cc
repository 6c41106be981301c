// Sliding motions on switching surfaces (Filippov) and roots that a step-end sign check misses,
// against closed forms, under both integrators.

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/lyapunov.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/solver/simulator.h"
#include "hytrack/solver/polynomial_sign.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using testing::BangBangLaw;
using testing::RelayLaw;
using testing::ZeroLaw;

SimulatorOptions Options(IntegrationMethod method, double output_dt = 0.0) {
  return testing::TightOptions(method, output_dt);
}

const IntegrationMethod kBoth[] = {IntegrationMethod::kAdams, IntegrationMethod::kAffine};

// The plant ẍ = c + u alone under `law` (constant force c).
HybridProblem ConstantForcePlant(double c, std::shared_ptr<const TrackingLaw> law, State x0, double t_end,
                                 double eps = 0.5) {
  StandardForceParameters f;
  f.constant = c;
  return testing::OneDofProblem(std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(f), eps), std::move(law),
                                x0, t_end);
}

// The law's switching functions at (r, x) with r̈ = ra (on the paper's plant, h = G).
void SwitchingAt(const TrackingLaw& law, const State& r, const State& x, double ra, double* s) {
  const auto plant = testing::GravityPlant(0.5);
  const Eigen::VectorXd rq = testing::Vec1(r(0)), rv = testing::Vec1(r(1)), a = testing::Vec1(ra);
  const Eigen::VectorXd q = testing::Vec1(x(0)), v = testing::Vec1(x(1)), h = testing::Vec1(10.0);
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(1, 1);
  const ImpactHistory history;
  law.SwitchingFunctions(LawInput(0.0, rq, rv, a, q, v, M, h, *plant, history), s);
}

// The law's ṡ along a field matches the finite difference of s along it.
TEST(SwitchingRates, LawTwelveMatchesFiniteDifference) {
  const std::shared_ptr<const TrackingLaw> law = testing::PaperLaw("dissipative");
  const auto plant = testing::GravityPlant(0.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 50; ++k) {
    // Along the field (ṙ, ẋ) = ((r2, r̈), (x2, ẍ)) with random accelerations.
    const State r(u(rng), u(rng)), x(u(rng), u(rng));
    const double ra = u(rng), xa = u(rng);
    const State dr(r(1), ra), dx(x(1), xa);
    const Eigen::VectorXd rq = testing::Vec1(r(0)), rv = testing::Vec1(r(1)), a_r = testing::Vec1(ra);
    const Eigen::VectorXd q = testing::Vec1(x(0)), v = testing::Vec1(x(1)), a_x = testing::Vec1(xa);
    const Eigen::VectorXd h_x = testing::Vec1(10.0);
    const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(1, 1);
    const ImpactHistory history;
    double rates[3], plus[3], minus[3];
    ASSERT_TRUE(law->SwitchingRates(LawInput(0.0, rq, rv, a_r, q, v, M, h_x, *plant, history), a_x, rates));
    const double h = 1e-6;
    SwitchingAt(*law, r + h * dr, x + h * dx, ra, plus);
    SwitchingAt(*law, r - h * dr, x - h * dx, ra, minus);
    for (int i = 0; i < 3; ++i) {
      const double fd = (plus[i] - minus[i]) / (2.0 * h);
      EXPECT_NEAR(rates[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "s_" << i << " at " << k;
    }
  }
}

TEST(SwitchingRates, DefaultIsNotProvided) {
  const BangBangLaw law(1.0, -1.0, 1.0);
  const auto plant = testing::GravityPlant(0.5);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(1, 1);
  const ImpactHistory history;
  double rate = 0.0;
  EXPECT_FALSE(law.SwitchingRates(LawInput(0.0, zero, zero, zero, zero, zero, M, zero, *plant, history), zero, &rate));
}

// The relay ẍ = c + u, u = ∓U on s = (x1 − L) + x2 ≷ 0, with c = 3/2, U = 1, from
// x(0) = (L + 3, −2): in mode 0 (u = −1) e = x1 − L = 3 − 2t + t²/4 and x2 = −2 + t/2, so s = 0
// at t_e = 3 − √5 with x2 = −φ (φ the golden ratio). There ṡ₊ = x2 + c − U = −φ + 1/2 < 0 and
// ṡ₋ = x2 + c + U = 5/2 − φ > 0: the surface attracts. On it e' = −e, so e = φ e^{−(t − t_e)},
// u_eq = −x2 − c = e − 3/2, α = (U − u_eq)/(2U), until u_eq reaches −U (α = 1) at e = 1/2:
// t_x = t_e + ln(2φ), leaving into mode 0.
TEST(Sliding, RelayEntryAndExitMatchClosedForm) {
  const double L = 5.0, c = 1.5, U = 1.0;
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const double t_enter = 3.0 - std::sqrt(5.0), t_exit = t_enter + std::log(2.0 * phi);
  for (IntegrationMethod method : kBoth) {
    const HybridProblem p =
        ConstantForcePlant(c, std::make_shared<RelayLaw>(L, U), State(L + 3.0, -2.0), 3.0);
    const SimulationResult res = Simulator(Options(method, 0.01)).Simulate(p);
    ASSERT_TRUE(res.ReachedEnd()) << ToString(method) << ": " << res.message;
    const std::vector<SlidingInterval> sliding = res.arc.SlidingIntervals();
    ASSERT_EQ(sliding.size(), 1u) << ToString(method);
    EXPECT_NEAR(sliding[0].start, t_enter, 1e-9) << ToString(method);
    EXPECT_NEAR(sliding[0].end, t_exit, 1e-9) << ToString(method);
    EXPECT_EQ(sliding[0].mode_positive, 0);
    EXPECT_EQ(sliding[0].mode_negative, 1);
    int checked = 0;
    for (const ArcSample& s : res.arc.samples) {
      if (s.kind != SampleKind::kGrid) continue;
      const bool inside = s.t > t_enter + 1e-9 && s.t < t_exit - 1e-9;
      EXPECT_EQ(s.sliding(), inside) << ToString(method) << " t = " << s.t;
      if (!inside) continue;
      const double e = phi * std::exp(-(s.t - t_enter));
      EXPECT_NEAR(s.q(0) - L, e, 1e-9) << ToString(method) << " t = " << s.t;
      EXPECT_NEAR(s.v(0), -e, 1e-9) << ToString(method) << " t = " << s.t;
      EXPECT_NEAR(s.u(0), e - c, 1e-8) << ToString(method) << " t = " << s.t;  // Utkin's u_eq
      ++checked;
    }
    EXPECT_GT(checked, 100) << ToString(method);
    // The event log: α and both rates at entry and exit, from the closed form.
    int logged = 0;
    for (const HybridEvent& e : res.arc.events) {
      if (e.kind == EventKind::kSlidingStart) {
        EXPECT_NEAR(e.sliding.rate_positive, -phi + 0.5, 1e-8);
        EXPECT_NEAR(e.sliding.rate_negative, 2.5 - phi, 1e-8);
        EXPECT_NEAR(e.sliding.alpha, (2.5 - phi) / 2.0, 1e-8);
        ++logged;
      } else if (e.kind == EventKind::kSlidingEnd) {
        EXPECT_EQ(e.sliding.reason, "alpha = 1");
        EXPECT_NEAR(e.sliding.rate_positive, 0.0, 1e-8);
        EXPECT_NEAR(e.sliding.alpha, 1.0, 1e-8);
        EXPECT_EQ(e.mode_after, 0);
        ++logged;
      }
    }
    EXPECT_EQ(logged, 2) << ToString(method);
  }
}

// The same relay with switching = stop ends the run where the sliding motion begins.
TEST(Sliding, StopRuleEndsTheRunAtTheEntry) {
  const double t_enter = 3.0 - std::sqrt(5.0);
  for (IntegrationMethod method : kBoth) {
    SimulatorOptions o = Options(method);
    o.switching = SwitchingRule::kStop;
    const SimulationResult res = Simulator(o).Simulate(
        ConstantForcePlant(1.5, std::make_shared<RelayLaw>(5.0, 1.0), State(8.0, -2.0), 3.0));
    EXPECT_EQ(res.status, SimulationStatus::kChattering) << ToString(method);
    EXPECT_NEAR(res.end_time, t_enter, 1e-9) << ToString(method);
    EXPECT_NE(res.message.find("sliding motion begins"), std::string::npos) << res.message;
  }
}

// A law without SwitchingRates cannot slide: its sliding motion ends the run with chattering,
// and the message says why. u = −1 for x2 ≥ 0, +1 for x2 < 0 slides on x2 = 0.
TEST(Sliding, LawWithoutRatesEndsWithChatteringSayingSo) {
  HybridProblem p = ConstantForcePlant(0.0, std::make_shared<BangBangLaw>(0.0, -1.0, 1.0, true),
                                       State(1.0, 0.5), 2.0);
  const SimulationResult res = Simulator(Options(IntegrationMethod::kAdams)).Simulate(p);
  EXPECT_EQ(res.status, SimulationStatus::kChattering);
  EXPECT_NE(res.message.find("gives no SwitchingRates"), std::string::npos) << res.message;
}

// A grazing impact: ẍ = 1 from x(0) = (1, −v) with v² = 2 + 2d dips to x1 = −d = −1e-6 for
// 2√(2d) = 2.8 ms and returns. The constraint is hit at t* = v − √(2d) with speed √(2d). A
// step-end sign check misses it (certify_roots off: no impact); watching x2 finds it.
TEST(MissedRoots, GrazingImpactIsFoundByBothIntegrators) {
  const double d = 1e-6, v = std::sqrt(2.0 + 2.0 * d);
  const double t_hit = v - std::sqrt(2.0 * d);
  for (IntegrationMethod method : kBoth) {
    const HybridProblem p =
        ConstantForcePlant(1.0, std::make_shared<ZeroLaw>(), State(1.0, -v), 4.0);
    SimulatorOptions unchecked = Options(method);
    unchecked.certify_roots = false;
    EXPECT_TRUE(Simulator(unchecked).Simulate(p).arc.PlantImpactTimes().empty())
        << ToString(method) << ": the step-end check alone should miss this impact";
    const SimulationResult res = Simulator(Options(method)).Simulate(p);
    ASSERT_TRUE(res.ReachedEnd()) << ToString(method) << ": " << res.message;
    const std::vector<double> impacts = res.arc.PlantImpactTimes();
    ASSERT_EQ(impacts.size(), 1u) << ToString(method);
    // The root of g_N at rtol = 1e-12 (|δg| ≈ 1e-12) is ill-conditioned at the graze's speed
    // √(2d) = 1.4e-3: δt = |δg|/√(2d) ≈ 1e-9.
    EXPECT_NEAR(impacts[0], t_hit, 2e-9) << ToString(method);
    EXPECT_NEAR(res.arc.events.back().pre.v(0), -std::sqrt(2.0 * d), 2e-9) << ToString(method);
  }
}

// A switching function that dips and returns: s = x1 − 1/2 under ẍ = 1 from x(0) = (3/2, −v),
// v² = 2 + 2d, is negative on (v − √(2d), v + √(2d)): two mode switches that a step-end check
// misses, both found.
TEST(MissedRoots, DipAndReturnSwitchingFunctionIsFoundByBothIntegrators) {
  const double d = 1e-6, v = std::sqrt(2.0 + 2.0 * d);
  for (IntegrationMethod method : kBoth) {
    const HybridProblem p = ConstantForcePlant(
        1.0, std::make_shared<BangBangLaw>(0.5, 0.0, 0.0), State(1.5, -v), 4.0);
    SimulatorOptions unchecked = Options(method);
    unchecked.certify_roots = false;
    EXPECT_EQ(Simulator(unchecked).Simulate(p).arc.Count(EventKind::kModeSwitch), 0)
        << ToString(method) << ": the step-end check alone should miss the dip";
    const SimulationResult res = Simulator(Options(method)).Simulate(p);
    ASSERT_TRUE(res.ReachedEnd()) << ToString(method) << ": " << res.message;
    std::vector<double> switches;
    for (const HybridEvent& e : res.arc.events) {
      if (e.kind == EventKind::kModeSwitch) switches.push_back(e.t);
    }
    ASSERT_EQ(switches.size(), 2u) << ToString(method);
    // The roots of a shallow dip are ill-conditioned: |ṡ| = √(2d) there, so an error δ in s
    // moves them by δ/√(2d).
    EXPECT_NEAR(switches[0], v - std::sqrt(2.0 * d), 1e-7) << ToString(method);
    EXPECT_NEAR(switches[1], v + std::sqrt(2.0 * d), 1e-7) << ToString(method);
  }
}

// The regularised law (switching = smooth, the modes blended by ½(1 + tanh(s/δ))) is an
// independent computation of the same motion: as δ → 0 its impact times after a sliding phase
// approach Filippov's. Law (12) from x(0) = (1, −1) slides on V_c = V_a from t = 2.1222 to
// 2.1620; the first plant impact after it is compared. Measured rate: about δ^(2/3) (errors
// 8e-5, 2e-5, 4e-6 s for δ = 1e-4, 1e-5, 1e-6; the known order of the exit delay from a
// boundary layer at a tangency), so each decade must cut the error by more than 3.
TEST(Sliding, SmoothRegularisationConvergesToFilippov) {
  Scenario scenario = Scenario::Paper();
  testing::SetX0(&scenario, State(1.0, -1.0));
  const HybridProblem p = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  auto first_impact_after = [&](const SimulatorOptions& o, double t) {
    const SimulationResult res = Simulator(o).Simulate(p);
    EXPECT_TRUE(res.ReachedEnd()) << res.message;
    for (double ti : res.arc.PlantImpactTimes()) {
      if (ti > t) return ti;
    }
    return -1.0;
  };
  SimulatorOptions filippov = Options(IntegrationMethod::kAdams);
  const SimulationResult exact = Simulator(filippov).Simulate(p);
  const std::vector<SlidingInterval> sliding = exact.arc.SlidingIntervals();
  ASSERT_FALSE(sliding.empty());
  const double t_after = sliding.front().end;
  const double reference = first_impact_after(filippov, t_after);
  double previous = 1.0;
  for (double delta : {1e-4, 1e-5, 1e-6}) {
    SimulatorOptions smooth = Options(IntegrationMethod::kBdf);
    smooth.rtol = 1e-10;
    smooth.switching = SwitchingRule::kSmooth;
    smooth.smoothing_width = delta;
    const double error = std::abs(first_impact_after(smooth, t_after) - reference);
    EXPECT_LT(error, previous / 3.0) << "delta = " << delta;
    previous = error;
  }
  EXPECT_LT(previous, 1e-5);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// CertifiedSign is a proof: wherever it returns a sign for [a, b], the polynomial has that sign
// at every point there (checked densely in long double), and it decides simple cases.
TEST(PolynomialSign, CertifiedSignsHoldEverywhereOnTheInterval) {
  const double line[] = {-0.5, 1.0};  // τ − 1/2
  EXPECT_EQ(CertifiedSign(line, 1, 0.6, 1.0, 0.0), 1);
  EXPECT_EQ(CertifiedSign(line, 1, 0.0, 0.4, 0.0), -1);
  EXPECT_EQ(CertifiedSign(line, 1, 0.0, 1.0, 0.0), 0);
  const double dip[] = {0.25 - 1e-6, -1.0, 1.0};  // (τ − 1/2)² − 1e-6: two roots near 1/2
  EXPECT_EQ(CertifiedSign(dip, 2, 0.0, 0.2, 0.0), 1);  // q0 = 0.16 > 0.8·0.1 + 0.1²
  EXPECT_EQ(CertifiedSignFromZero(dip, 2, 0.1, 0.0), 1);  // 0.25 > 0.1 + 0.01
  EXPECT_EQ(CertifiedSign(dip, 2, 0.0, 1.0, 0.0), 0);
  EXPECT_EQ(CertifiedSign(dip, 2, 0.4999, 0.5001, 0.0), -1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> c(-1.0, 1.0), end(0.0, 2.0);
  int decided = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int degree = 1 + trial % 12;
    double p[13];
    for (int k = 0; k <= degree; ++k) p[k] = c(rng) / (k + 1);
    double a = end(rng), b = end(rng);
    if (a > b) std::swap(a, b);
    const int sign = CertifiedSign(p, degree, a, b, 0.0);
    const int from_zero = CertifiedSignFromZero(p, degree, b, 0.0);
    for (int i = 0; i <= 200; ++i) {
      const long double tau = a + (b - a) * i / 200.0L;
      long double value = 0.0L;
      for (int k = degree; k >= 0; --k) value = value * tau + p[k];
      if (sign != 0) {
        EXPECT_GT(sign * value, 0.0L) << "trial " << trial << " at " << double(tau);
      }
      const long double t0 = b * i / 200.0L;
      long double v0 = 0.0L;
      for (int k = degree; k >= 0; --k) v0 = v0 * t0 + p[k];
      if (from_zero != 0) {
        EXPECT_GT(from_zero * v0, 0.0L) << "trial " << trial;
      }
    }
    decided += sign != 0;
  }
  EXPECT_GT(decided, 200);  // it does decide, not just refuse
}

}  // namespace
}  // namespace hytrack
