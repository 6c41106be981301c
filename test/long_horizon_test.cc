// Long horizons: a streamed run (ArcObserver) gets exactly the arc an in-memory run keeps, its
// evaluation (TrackingEvaluator) is the batch one, the streaming impact matcher agrees with the
// brute-force nearest-neighbour rule, capped lists keep exact counts, and an observer can stop a
// run (kInterrupted).

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

// Keeps what it is given, and asks to stop at `stop_at`.
class RecordingObserver : public ArcObserver {
 public:
  explicit RecordingObserver(double stop_at = std::numeric_limits<double>::infinity())
      : stop_at_(stop_at) {}
  void OnSample(const ArcSample& s) override { arc.samples.push_back(s); }
  void OnEvent(const HybridEvent& e) override { arc.events.push_back(e); }
  bool KeepGoing(double t) override { return t < stop_at_; }
  HybridArc arc;

 private:
  double stop_at_;
};

void ExpectSameSample(const ArcSample& a, const ArcSample& b) {
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.j_r, b.j_r);
  EXPECT_EQ(a.j_x, b.j_x);
  EXPECT_EQ(a.r_q, b.r_q);
  EXPECT_EQ(a.r_v, b.r_v);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.sliding_mode, b.sliding_mode);
  EXPECT_EQ(a.kind, b.kind);
}

// NaN-aware equality of two evaluation scalars.
void ExpectSame(double a, double b, const char* what) {
  if (std::isnan(a)) {
    EXPECT_TRUE(std::isnan(b)) << what;
  } else {
    EXPECT_EQ(a, b) << what;
  }
}

void ExpectSamePairs(const std::vector<ImpactPair>& a, const std::vector<ImpactPair>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].reference_time, b[k].reference_time) << k;
    ExpectSame(a[k].plant_time, b[k].plant_time, "plant_time");
    ExpectSame(a[k].mismatch, b[k].mismatch, "mismatch");
    EXPECT_EQ(a[k].matched, b[k].matched) << k;
  }
}

void ExpectSameEvaluation(const TrackingEvaluation& a, const TrackingEvaluation& b) {
  ExpectSame(a.d_eps_initial, b.d_eps_initial, "d_eps_initial");
  ExpectSame(a.d_eps_final, b.d_eps_final, "d_eps_final");
  ExpectSame(a.d_eps_ultimate, b.d_eps_ultimate, "d_eps_ultimate");
  ExpectSame(a.observed_rate, b.observed_rate, "observed_rate");
  ExpectSame(a.lyapunov_max_rise_flow, b.lyapunov_max_rise_flow, "rise flow");
  ExpectSame(a.lyapunov_max_rise_jump, b.lyapunov_max_rise_jump, "rise jump");
  ExpectSame(a.lyapunov_max_rise_sliding, b.lyapunov_max_rise_sliding, "rise sliding");
  ExpectSame(a.max_matched_mismatch, b.max_matched_mismatch, "max mismatch");
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.reference_impact_count, b.reference_impact_count);
  EXPECT_EQ(a.plant_impact_count, b.plant_impact_count);
  EXPECT_EQ(a.missed_impacts, b.missed_impacts);
  EXPECT_EQ(a.extra_impacts, b.extra_impacts);
  EXPECT_EQ(a.sticking_count, b.sticking_count);
  EXPECT_EQ(a.sliding_count, b.sliding_count);
  EXPECT_EQ(a.sliding_time, b.sliding_time);
  EXPECT_EQ(a.StuckAtEnd(), b.StuckAtEnd());
  ExpectSamePairs(a.last_matched, b.last_matched);
}

// The paper's scenario from a start where law (12) slides (README) and one where it does not.
Scenario PaperFrom(State x0, double t_end) {
  Scenario s = Scenario::Paper();
  testing::SetX0(&s, x0);
  s.t_end = t_end;
  return s;
}

TEST(StreamedRun, ObserverGetsExactlyTheArcAndTheResultKeepsNone) {
  for (const State& x0 : {State(7.0, 2.0), State(1.0, -1.0)}) {
    for (const ReferenceSource source : {ReferenceSource::kIntegrated, ReferenceSource::kClosedForm}) {
      Scenario s = PaperFrom(x0, 30.0);
      s.reference_source = source;
      for (const ControllerSpec& spec : s.controllers) {
        const Simulator sim(s.solver);
        const HybridProblem problem = s.MakeProblem(spec);
        const SimulationResult kept = sim.Simulate(problem);
        RecordingObserver observer;
        const SimulationResult streamed = sim.Simulate(problem, &observer);
        EXPECT_TRUE(streamed.arc.samples.empty());
        EXPECT_TRUE(streamed.arc.events.empty());
        ASSERT_EQ(observer.arc.samples.size(), kept.arc.samples.size()) << spec.name;
        for (std::size_t k = 0; k < kept.arc.samples.size(); ++k) {
          ExpectSameSample(observer.arc.samples[k], kept.arc.samples[k]);
        }
        ASSERT_EQ(observer.arc.events.size(), kept.arc.events.size()) << spec.name;
        for (std::size_t k = 0; k < kept.arc.events.size(); ++k) {
          EXPECT_EQ(observer.arc.events[k].t, kept.arc.events[k].t);
          EXPECT_EQ(observer.arc.events[k].kind, kept.arc.events[k].kind);
          EXPECT_EQ(observer.arc.events[k].post.q, kept.arc.events[k].post.q);
          EXPECT_EQ(observer.arc.events[k].post.v, kept.arc.events[k].post.v);
          EXPECT_EQ(observer.arc.events[k].post.r_q, kept.arc.events[k].post.r_q);
        }
        EXPECT_EQ(streamed.status, kept.status);
        EXPECT_EQ(streamed.end_time, kept.end_time);
        // The counters the result keeps without its arc.
        EXPECT_EQ(kept.reference_jumps, static_cast<int>(kept.arc.ReferenceImpactTimes().size()));
        EXPECT_EQ(kept.plant_jumps, static_cast<int>(kept.arc.PlantImpactTimes().size()));
        EXPECT_EQ(kept.mode_switches, kept.arc.Count(EventKind::kModeSwitch));
        EXPECT_EQ(streamed.mode_switches, kept.mode_switches);
        EXPECT_EQ(streamed.requested_end, 30.0);
      }
    }
  }
}

// The streamed evaluation is the batch one, field by field, for every law, with sliding (from
// (1, −1)), sticking (pd) and a sampled implementation (ultimate window).
TEST(StreamedRun, EvaluationEqualsTheBatchEvaluation) {
  for (const State& x0 : {State(7.0, 2.0), State(1.0, -1.0)}) {
    for (const double h : {0.0, 0.01}) {
      Scenario s = PaperFrom(x0, 30.0);
      for (ControllerSpec& spec : s.controllers) spec.implementation.sample_period = h;
      const Simulator sim(s.solver);
      for (const ControllerSpec& spec : s.controllers) {
        SCOPED_TRACE(spec.name + " h = " + std::to_string(h));
        const TrackingEvaluationOptions options = EvaluationOptionsFor(s, spec);
        const SimulationResult kept = sim.Simulate(s.MakeProblem(spec));
        const TrackingEvaluation batch =
            EvaluateTracking(kept, s.Yardstick(), options);
        TrackingEvaluationOptions streaming = options;
        streaming.keep_series = false;
        TrackingEvaluator evaluator(s.Yardstick(), streaming, s.t0, s.t_end);
        const SimulationResult streamed = sim.Simulate(s.MakeProblem(spec), &evaluator);
        const TrackingEvaluation e = evaluator.Finish(streamed);
        ExpectSameEvaluation(e, batch);
        ExpectSamePairs(e.impact_pairs, batch.impact_pairs);
        EXPECT_EQ(e.reference_impacts, batch.reference_impacts);
        EXPECT_EQ(e.plant_impacts, batch.plant_impacts);
        EXPECT_TRUE(e.d_eps.empty());
        EXPECT_EQ(batch.d_eps.size(), kept.arc.samples.size());
        EXPECT_EQ(e.Narrative(streamed), batch.Narrative(kept));
        // A sweep's evaluator: the last window's d_ε² kept, roots and logarithms at the end,
        // the rate only when the verdict needs it; every other number the same to the bit.
        TrackingEvaluationOptions sweep = streaming;
        sweep.always_fit_rate = false;
        TrackingEvaluator deferred(s.Yardstick(), sweep, s.t0, s.t_end);
        const TrackingEvaluation d = deferred.Finish(sim.Simulate(s.MakeProblem(spec), &deferred));
        const bool rate_decides = batch.verdict == "converging" || batch.verdict == "not_converging";
        if (rate_decides) {
          ExpectSameEvaluation(d, batch);
        } else {
          EXPECT_TRUE(std::isnan(d.observed_rate));
          TrackingEvaluation without_rate = batch;
          without_rate.observed_rate = std::numeric_limits<double>::quiet_NaN();
          ExpectSameEvaluation(d, without_rate);
        }
        EXPECT_EQ(d.verdict, batch.verdict);
        ExpectSame(d.time_to_converge, batch.time_to_converge, "time_to_converge");
      }
    }
  }
}

// The rule the streaming matcher must reproduce, written the obvious way (quadratic): each
// reference impact's nearest plant impact (the first on a tie), matched when nearer than half
// the interval to its neighbouring reference impacts (half |t| when it is the only one).
struct BruteForceMatch {
  std::vector<ImpactPair> pairs;
  long missed = 0;
  long extra = 0;
};

BruteForceMatch MatchByBruteForce(const std::vector<double>& ref, const std::vector<double>& plant) {
  BruteForceMatch m;
  std::vector<char> used(plant.size(), 0);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    ImpactPair p;
    p.reference_time = ref[k];
    p.plant_time = p.mismatch = std::nan("");
    std::size_t best = plant.size();
    for (std::size_t i = 0; i < plant.size(); ++i) {
      if (best == plant.size() || std::abs(plant[i] - ref[k]) < std::abs(plant[best] - ref[k])) best = i;
    }
    if (best < plant.size()) {
      p.plant_time = plant[best];
      p.mismatch = plant[best] - ref[k];
      double window = std::numeric_limits<double>::infinity();
      if (k > 0) window = std::min(window, 0.5 * (ref[k] - ref[k - 1]));
      if (k + 1 < ref.size()) window = std::min(window, 0.5 * (ref[k + 1] - ref[k]));
      if (!std::isfinite(window)) window = 0.5 * std::abs(ref[k]);
      p.matched = std::abs(p.mismatch) < window;
      if (p.matched) used[best] = 1;
    }
    m.missed += p.matched ? 0 : 1;
    m.pairs.push_back(p);
  }
  for (char u : used) m.extra += u ? 0 : 1;
  return m;
}

HybridEvent Impact(double t, EventCopy copy) {
  HybridEvent e;
  e.t = t;
  e.kind = EventKind::kImpact;
  e.copy = copy;
  return e;
}

TEST(TrackingEvaluator, ImpactMatchingAgreesWithTheBruteForceRule) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> gap(0.0, 1.0), jitter(-0.6, 0.6), coin(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    // Reference impacts with random gaps; plant impacts near some, extra ones, gaps, and some
    // simultaneous with the reference (EventCopy::kBoth); sometimes none at all.
    std::vector<double> ref, plant;
    std::vector<HybridEvent> events;
    double t = 0.0;
    const int n = 1 + static_cast<int>(coin(rng) * 30);
    const double plant_rate = coin(rng);
    for (int k = 0; k < n; ++k) {
      t += 0.05 + gap(rng);
      ref.push_back(t);
      if (coin(rng) < 0.1 * plant_rate) {
        plant.push_back(t);
        continue;
      }
      if (coin(rng) < plant_rate) plant.push_back(t + jitter(rng) * gap(rng));
      if (coin(rng) < 0.2 * plant_rate) plant.push_back(t + 2.0 * jitter(rng));
    }
    std::sort(plant.begin(), plant.end());
    std::size_t i = 0, k = 0;
    while (i < plant.size() || k < ref.size()) {
      if (k < ref.size() && i < plant.size() && plant[i] == ref[k]) {
        events.push_back(Impact(ref[k++], EventCopy::kBoth));
        ++i;
      } else if (k < ref.size() && (i == plant.size() || ref[k] < plant[i])) {
        events.push_back(Impact(ref[k++], EventCopy::kReference));
      } else {
        events.push_back(Impact(plant[i++], EventCopy::kPlant));
      }
    }
    const BruteForceMatch expected = MatchByBruteForce(ref, plant);
    for (const long cap : {10000L, 3L, 1L}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " cap " + std::to_string(cap));
      TrackingEvaluationOptions o;
      o.list_cap = cap;
      o.horizon_tolerance = 0.0;  // the last impact is at t_end: matching, not the horizon rule
            const PaperExample ex;
      TrackingEvaluator evaluator(TrackingYardstick::For(testing::GravityPlant(0.8), testing::Vec1(0.0),
                                                         Eigen::MatrixXd::Identity(2, 2)),
                                  o, 0.0, t);
      for (const HybridEvent& e : events) evaluator.OnEvent(e);
      const TrackingEvaluation ev = evaluator.Finish(SimulationResult());
      EXPECT_EQ(ev.missed_impacts, expected.missed);
      EXPECT_EQ(ev.extra_impacts, expected.extra);
      EXPECT_EQ(ev.reference_impact_count, static_cast<long>(ref.size()));
      EXPECT_EQ(ev.plant_impact_count, static_cast<long>(plant.size()));
      const std::size_t listed = std::min<std::size_t>(ref.size(), static_cast<std::size_t>(cap));
      ExpectSamePairs(ev.impact_pairs,
                      std::vector<ImpactPair>(expected.pairs.begin(), expected.pairs.begin() + listed));
      std::vector<ImpactPair> matched;
      double max_mismatch = std::nan("");
      for (const ImpactPair& p : expected.pairs) {
        if (!p.matched) continue;
        matched.push_back(p);
        max_mismatch = std::fmax(max_mismatch, std::abs(p.mismatch));
      }
      if (matched.size() > 3) matched.erase(matched.begin(), matched.end() - 3);
      ExpectSamePairs(ev.last_matched, matched);
      ExpectSame(ev.max_matched_mismatch, max_mismatch, "max mismatch");
    }
  }
}

// 300 s with list_cap = 5: the lists stop at 5 entries, every count and statistic is the
// uncapped one's.
TEST(TrackingEvaluator, CappedListsKeepExactCounts) {
  Scenario s = PaperFrom(State(7.0, 2.0), 300.0);
  s.reference_source = ReferenceSource::kClosedForm;
  s.solver.output_dt = 0.1;
  for (const ControllerSpec& spec : s.controllers) {
    SCOPED_TRACE(spec.name);
    const SimulationResult r = Simulator(s.solver).Simulate(s.MakeProblem(spec));
    TrackingEvaluationOptions full = EvaluationOptionsFor(s, spec), capped = full;
    capped.list_cap = 5;
    const TrackingEvaluation a = EvaluateTracking(r, s.Yardstick(), full);
    const TrackingEvaluation b = EvaluateTracking(r, s.Yardstick(), capped);
    ExpectSameEvaluation(a, b);
    ASSERT_GT(a.reference_impact_count, 5);
    EXPECT_EQ(b.reference_impacts.size(), 5u);
    EXPECT_EQ(b.impact_pairs.size(), 5u);
    EXPECT_EQ(b.plant_impacts.size(), std::min<std::size_t>(5, a.plant_impacts.size()));
    ExpectSamePairs(b.impact_pairs, std::vector<ImpactPair>(a.impact_pairs.begin(), a.impact_pairs.begin() + 5));
    EXPECT_EQ(b.Narrative(r), a.Narrative(r));
  }
}

TEST(StreamedRun, ObserverStopsTheRunWithStatusInterrupted) {
  const Scenario s = PaperFrom(State(7.0, 2.0), 30.0);
  RecordingObserver observer(7.5);
  const SimulationResult r =
      Simulator(s.solver).Simulate(s.MakeProblem(s.SpecFor("dissipative")), &observer);
  EXPECT_EQ(r.status, SimulationStatus::kInterrupted);
  EXPECT_EQ(ToString(r.status), "interrupted");
  EXPECT_GE(r.end_time, 7.5);
  EXPECT_LT(r.end_time, 7.6);  // the first step that ends past 7.5
  ASSERT_FALSE(observer.arc.samples.empty());
  EXPECT_EQ(observer.arc.samples.back().t, r.end_time);
  EXPECT_NE(r.message.find("interrupted at t = "), std::string::npos) << r.message;
  // The grid rows before the stop are all there: 0.01 s apart from t0 up to the stop.
  long grid = 0;
  for (const ArcSample& a : observer.arc.samples) grid += a.kind == SampleKind::kGrid ? 1 : 0;
  EXPECT_EQ(grid, static_cast<long>(std::floor(r.end_time / 0.01 + 1e-9)) + 1);
}

// A sampled law's steps all end at a sample (a stop time): the observer is asked after those
// too, so a sampled run can be stopped as well.
TEST(StreamedRun, SampledRunCanBeStopped) {
  Scenario s = PaperFrom(State(7.0, 2.0), 30.0);
  ControllerSpec spec = s.SpecFor("dissipative");
  spec.implementation.sample_period = 0.01;
  RecordingObserver observer(4.0);
  const SimulationResult r = Simulator(s.solver).Simulate(s.MakeProblem(spec), &observer);
  EXPECT_EQ(r.status, SimulationStatus::kInterrupted);
  EXPECT_GE(r.end_time, 4.0);
  EXPECT_LE(r.end_time, 4.01 + 1e-9);  // within one sample period
  EXPECT_EQ(observer.arc.samples.back().t, r.end_time);
}

// RunComparison with keep_going: the run it stops ends interrupted, the laws after it are not
// run, and the arc up to the stop is kept in memory.
TEST(StreamedRun, ComparisonStopsWhereKeepGoingSaysSo) {
  const Scenario s = PaperFrom(State(7.0, 2.0), 30.0);
  const std::vector<ControllerRun> runs = RunComparison(s, {}, [](double t) { return t < 5.0; });
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].spec.name, s.controllers[0].name);
  EXPECT_EQ(runs[0].result.status, SimulationStatus::kInterrupted);
  ASSERT_FALSE(runs[0].result.arc.samples.empty());
  EXPECT_EQ(runs[0].result.arc.samples.back().t, runs[0].result.end_time);
  EXPECT_GE(runs[0].result.end_time, 5.0);
  EXPECT_EQ(runs[0].evaluation.d_eps.size(), runs[0].result.arc.samples.size());
  EXPECT_FALSE(runs[0].evaluation.converged);  // a run that did not reach its end is not judged
}

}  // namespace
}  // namespace hytrack
