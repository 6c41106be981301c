// Theorem 2 checked along simulated closed-loop runs, and the paper's claims on its example.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

struct ClosedLoopRun {
  SimulationResult result;
  TrackingEvaluation evaluation;
};

ClosedLoopRun RunPaper(const std::string& law, State x0, double t_end) {
  const PaperExample ex;
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.reference_source = ReferenceSource::kClosedForm;  // exact phase over long horizons
  p.law = testing::PaperLaw(law, ex);
  testing::SetX0(&p, x0);
  p.t_end = t_end;
  SimulatorOptions o;
  o.output_dt = 0.01;
  ClosedLoopRun run;
  run.result = Simulator(o).Simulate(p);
  run.evaluation = EvaluateTracking(run.result, testing::PaperYardstick(ex));
  return run;
}

double DecayRateBound() {
  const PaperExample ex;
  return CheckTheoremTwo(ex.gains.P, ex.gains.kp(0, 0), ex.gains.kd(0, 0)).decay_rate;  // ≈ 0.117
}

// (10b)–(10d) for law (12) near the reference r(0) = (0, 5): across every jump V does not rise,
// and in flow V(t + Δt) ≤ V(t) e^{−cΔt} with c from the LMI (13), up to the solver's tolerance.
TEST(TheoremTwo, LyapunovFunctionDecaysAlongRunsNearTheReference) {
  const double c = DecayRateBound();
  int jumps_checked = 0;
  for (double d1 : {0.0, 0.05, 0.3}) {
    for (double d2 : {-0.6, -0.1, 0.1, 0.6}) {
      const ClosedLoopRun run = RunPaper("dissipative", State(d1, 5.0 + d2), 15.0);
      ASSERT_TRUE(run.result.ReachedEnd()) << run.result.message;
      const auto& s = run.result.arc.samples;
      const auto& V = run.evaluation.lyapunov;
      const double noise = 1e-14 * V.front();
      for (size_t k = 0; k + 1 < s.size(); ++k) {
        if (s[k].kind == SampleKind::kPreJump && s[k + 1].kind == SampleKind::kPostJump) {
          EXPECT_LE(V[k + 1], V[k] * (1.0 + 1e-8) + noise) << "jump at t = " << s[k].t;
          ++jumps_checked;
        } else if (s[k].j_r == s[k + 1].j_r && s[k].j_x == s[k + 1].j_x) {
          const double dt = s[k + 1].t - s[k].t;
          EXPECT_LE(V[k + 1], V[k] * std::exp(-c * dt) * (1.0 + 1e-7) + noise)
              << "flow at t = " << s[k].t << ", x0 = (" << d1 << ", " << 5 + d2 << ")";
        }
      }
      EXPECT_LE(V.back(), V.front() * std::exp(-c * 15.0));
    }
  }
  EXPECT_GT(jumps_checked, 100);
}

// As printed, case b of (12) leaves ë_b = −K e_b + (1/ε − 1)(u_ff + f(r)) = −K e_b − 2.5 on the
// rising phase of the example: V_b is pushed up while the reference has jumped and the plant has
// not, which breaks (10d). The corrected law does not.
TEST(TheoremTwo, PrintedCaseBViolatesTheFlowCondition) {
  double printed_rise = -1.0, corrected_rise = -1.0;
  for (double d2 : {-0.6, 0.6}) {
    printed_rise = std::max(printed_rise,
                            RunPaper("dissipative-printed", State(0.0, 5.0 + d2), 15.0)
                                .evaluation.lyapunov_max_rise_flow);
    corrected_rise = std::max(corrected_rise, RunPaper("dissipative", State(0.0, 5.0 + d2), 15.0)
                                                  .evaluation.lyapunov_max_rise_flow);
  }
  EXPECT_GT(printed_rise, 1e-2);
  EXPECT_LT(corrected_rise, 1e-8);
}

// Section V: from x(0, 0) = (2, 10), d_ε → 0 while |x − r| keeps peaks at every impact whose
// height tends to the reference's velocity jump |r2⁻ − r2⁺| = v/ε + v = 15 and whose width, the
// impact-time mismatch, tends to zero.
TEST(PaperExample, DissipativeLawDrivesDEpsToZeroWithNarrowingPeaks) {
  const ClosedLoopRun run = RunPaper("dissipative", State(2.0, 10.0), 30.0);
  ASSERT_TRUE(run.result.ReachedEnd()) << run.result.message;
  const TrackingEvaluation& e = run.evaluation;
  EXPECT_TRUE(e.converged);
  EXPECT_LE(e.lyapunov.back(), e.lyapunov.front() * std::exp(-DecayRateBound() * 30.0));
  EXPECT_LT(e.d_eps_final, 1e-3 * e.d_eps_initial);
  EXPECT_EQ(e.missed_impacts, 0);
  EXPECT_EQ(e.extra_impacts, 0);
  ASSERT_GE(e.impact_pairs.size(), 9u);
  const double first = std::abs(e.impact_pairs.front().mismatch);
  const double last = std::abs(e.impact_pairs.back().mismatch);
  EXPECT_LT(last, 1e-3);
  EXPECT_LT(last, 1e-2 * first);
  // Peak of |x − r| between the two impacts of each of the last three pairs.
  const auto& s = run.result.arc.samples;
  for (size_t k = e.impact_pairs.size() - 3; k < e.impact_pairs.size(); ++k) {
    const ImpactPair& p = e.impact_pairs[k];
    const double lo = std::min(p.reference_time, p.plant_time);
    const double hi = std::max(p.reference_time, p.plant_time);
    double peak = 0.0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i].t >= lo && s[i].t <= hi) peak = std::max(peak, e.euclidean_error[i]);
    }
    EXPECT_NEAR(peak, 15.0, 0.15) << "impact pair at t = " << p.reference_time;
  }
}

// PD on the example: its Euclidean feedback fights the impact-time mismatch, the plant's impacts
// accumulate and it sticks. Once stuck (x = 0), f + u = −G + u_ff + k_p r1 + k_d r2, which is
// −2.5 + 2 − τ²/4 < 0 while u_ff = 7.5 (τ < 2) and at most −10 + 0.2·5 < 0 when u_ff = 0: the
// contact force stays positive and the plant never lifts off, so d_ε cannot converge.
TEST(PaperExample, PdBaselineComesToRestAndNeverLiftsOff) {
  const ClosedLoopRun run = RunPaper("pd", State(2.0, 10.0), 30.0);
  ASSERT_TRUE(run.result.ReachedEnd()) << run.result.message;
  const TrackingEvaluation& e = run.evaluation;
  ASSERT_EQ(e.sticking.size(), 1u);
  EXPECT_TRUE(e.sticking.front().open());
  EXPECT_EQ(run.result.arc.Count(EventKind::kZeno), 1);
  EXPECT_FALSE(e.converged);
  for (const ArcSample& s : run.result.arc.samples) {
    if (s.t > e.sticking.front().start + 1e-3) {
      EXPECT_GT(s.lambda, 0.0) << "t = " << s.t;
      EXPECT_EQ(testing::X(s), State(0.0, 0.0));
    }
  }
  // The reference goes on bouncing every T = 3 s after the plant stuck: ≥ ⌊(30 − t_stick)/3⌋.
  const double t_stick = e.sticking.front().start;
  const long after = std::count_if(e.reference_impacts.begin(), e.reference_impacts.end(),
                                   [&](double t) { return t > t_stick; });
  EXPECT_GE(after, static_cast<long>(std::floor((30.0 - t_stick) / 3.0)));
  EXPECT_GE(after, 5);
}

// The ideal law ((12) with ε = 1) on the ε = 1/2 plant: after the reference's impact it regulates
// x + r instead of x + r/ε, so Theorem 2's V (with the plant's ε) is not decreasing for it: (10d)
// fails in flow. That is what the theory predicts; that d_ε still happens to converge on this
// example is an observation (docs/theory/index.md), not a guarantee.
TEST(PaperExample, IdealLawBreaksTheoremTwosLyapunovFunction) {
  const ClosedLoopRun run = RunPaper("ideal", State(2.0, 10.0), 30.0);
  ASSERT_TRUE(run.result.ReachedEnd()) << run.result.message;
  EXPECT_GT(run.evaluation.lyapunov_max_rise_flow, 1e-2);
}

}  // namespace
}  // namespace hytrack
