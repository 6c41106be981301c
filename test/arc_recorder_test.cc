// ArcRecorder: the output grid t0 + k·output_dt from output_from to t_end, rows from the
// integrator's dense output, rows to an observer instead of the arc, and each row's u and λ.

#include "hytrack/solver/arc_recorder.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "hytrack/scenario/scenario.h"

namespace hytrack {
namespace {

// Dense output y(t) = (t, 2t, 3t, 4t) inside [0, 100]; nothing outside.
class LinearDense final : public SegmentIntegrator {
 public:
  void Restart(double, const double*, double) override {}
  int Step(double*, double*) override { return kStepTaken; }
  void RootsFound(int*) const override {}
  bool Dense(double t, double* y) const override {
    if (t < 0.0 || t > 100.0) return false;
    for (int i = 0; i < 4; ++i) y[i] = (i + 1) * t;
    return true;
  }
  std::string LastError() const override { return ""; }
  void AddStatistics(SimulationStatistics*) const override {}
};

class Rows final : public ArcObserver {
 public:
  void OnSample(const ArcSample& s) override { samples.push_back(s); }
  void OnEvent(const HybridEvent& e) override { events.push_back(e); }
  std::vector<ArcSample> samples;
  std::vector<HybridEvent> events;
};

class ArcRecorderTest : public ::testing::Test {
 protected:
  ArcRecorderTest()
      : scenario_(Scenario::Paper()), problem_(scenario_.MakeProblem(scenario_.SpecFor("pd"))) {}
  Scenario scenario_;
  HybridProblem problem_;  // integrated reference: the integrator's state is (r, x)
};

TEST_F(ArcRecorderTest, GridStartsAtOutputFromAndStopsAtTheHorizon) {
  SimulatorOptions o;
  o.output_dt = 0.25;
  o.output_from = 0.6;
  const ClosedLoopModel model(problem_, o);
  HybridArc arc;
  ArcRecorder recorder(problem_, o, model, nullptr, &arc);
  EXPECT_FALSE(recorder.GridCovers(0.5));
  EXPECT_TRUE(recorder.GridCovers(0.6));
  const LinearDense dense;
  recorder.GridUpTo(1.0, 1, 2, State::Zero(), State::Zero(), &dense);
  ASSERT_EQ(arc.samples.size(), 2u);  // 0.75 and 1.0: k = ceil(0.6 / 0.25) = 3 first
  EXPECT_DOUBLE_EQ(arc.samples[0].t, 0.75);
  EXPECT_DOUBLE_EQ(arc.samples[1].t, 1.0);
  EXPECT_EQ(arc.samples[0].j_r, 1);
  EXPECT_EQ(arc.samples[0].j_x, 2);
  EXPECT_EQ(arc.samples[0].kind, SampleKind::kGrid);
  EXPECT_DOUBLE_EQ(arc.samples[1].r(1), 2.0);  // y(1) = (1, 2, 3, 4) = (r, x)
  EXPECT_DOUBLE_EQ(arc.samples[1].x(1), 4.0);
  EXPECT_TRUE(recorder.LastRowAt(1.0));
  recorder.GridUpTo(1.0, 1, 2, State::Zero(), State::Zero(), &dense);  // nothing twice
  EXPECT_EQ(arc.samples.size(), 2u);
  // Up to t_end = 30 and no further: 1.25 … 30 is 116 more rows.
  recorder.GridUpTo(40.0, 1, 2, State::Zero(), State::Zero(), &dense);
  EXPECT_EQ(arc.samples.size(), 2u + 116u);
  EXPECT_DOUBLE_EQ(arc.samples.back().t, problem_.t_end);
}

TEST_F(ArcRecorderTest, NoGridWithoutOutputStep) {
  SimulatorOptions o;
  o.output_dt = 0.0;
  const ClosedLoopModel model(problem_, o);
  HybridArc arc;
  ArcRecorder recorder(problem_, o, model, nullptr, &arc);
  EXPECT_FALSE(recorder.GridCovers(0.0));
  recorder.GridUpTo(10.0, 0, 0, State::Zero(), State::Zero(), nullptr);
  EXPECT_TRUE(arc.samples.empty());
  EXPECT_FALSE(recorder.LastRowAt(0.0));
}

TEST_F(ArcRecorderTest, WithoutAnIntegratorTheGridHoldsTheGivenState) {
  SimulatorOptions o;
  o.output_dt = 0.5;
  const ClosedLoopModel model(problem_, o);
  HybridArc arc;
  ArcRecorder recorder(problem_, o, model, nullptr, &arc);
  recorder.GridUpTo(0.0, 0, 0, problem_.r0, problem_.x0, nullptr);
  ASSERT_EQ(arc.samples.size(), 1u);
  EXPECT_EQ(arc.samples[0].x, problem_.x0);
}

TEST_F(ArcRecorderTest, FailingDenseOutputThrows) {
  SimulatorOptions o;
  o.output_dt = 50.0;  // grid times 0, 50, 100 lie in the dense output's [0, 100] ...
  problem_.t_end = 200.0;
  const ClosedLoopModel model(problem_, o);
  HybridArc arc;
  ArcRecorder recorder(problem_, o, model, nullptr, &arc);
  const LinearDense dense;
  EXPECT_THROW(recorder.GridUpTo(150.0, 0, 0, State::Zero(), State::Zero(), &dense),
               std::runtime_error);  // ... 150 lies outside the dense output's [0, 100]
}

TEST_F(ArcRecorderTest, AnObserverGetsTheRowsAndEventsInsteadOfTheArc) {
  SimulatorOptions o;
  const ClosedLoopModel model(problem_, o);
  HybridArc arc;
  Rows rows;
  ArcRecorder recorder(problem_, o, model, &rows, &arc);
  recorder.Record(0.0, 0, 0, problem_.r0, problem_.x0, SampleKind::kStart);
  HybridEvent e;
  e.t = 3.0;
  recorder.Log(e);
  EXPECT_TRUE(arc.samples.empty());
  EXPECT_TRUE(arc.events.empty());
  ASSERT_EQ(rows.samples.size(), 1u);
  ASSERT_EQ(rows.events.size(), 1u);
  EXPECT_EQ(rows.samples[0].kind, SampleKind::kStart);
  EXPECT_EQ(rows.events[0].t, 3.0);
}

// u is the closed loop's input in the phase; λ of (2) is max(0, −(f + u)) only while stuck. At
// x = (0, 0) below a reference at (1, 0.5) the paper's f = −G = −10 outweighs the PD's u, so a
// stuck plant is held with λ = −(f + u) > 0.
TEST_F(ArcRecorderTest, RowsCarryTheInputAndTheContactForce) {
  SimulatorOptions o;
  ClosedLoopModel model(problem_, o);
  HybridArc arc;
  ArcRecorder recorder(problem_, o, model, nullptr, &arc);
  const State r(1.0, 0.5), x(0.0, 0.0);
  const ModelTerms m = model.Terms(0.5, r, x);
  const double u = model.Control(0.5, r, x, m);
  recorder.Record(0.5, 0, 0, r, x, SampleKind::kGrid);
  model.phase().stuck = true;
  recorder.Record(0.5, 0, 0, r, x, SampleKind::kGrid);
  ASSERT_EQ(arc.samples.size(), 2u);
  EXPECT_EQ(arc.samples[0].u, u);
  EXPECT_EQ(arc.samples[0].lambda, 0.0);  // free: no contact force
  EXPECT_DOUBLE_EQ(m.f_x, -10.0);
  ASSERT_LT(m.f_x + u, 0.0);
  EXPECT_DOUBLE_EQ(arc.samples[1].lambda, -(m.f_x + u));
  o.record_inputs = false;
  ArcRecorder bare(problem_, o, model, nullptr, &arc);
  bare.Record(0.5, 0, 0, r, x, SampleKind::kGrid);
  EXPECT_EQ(arc.samples.back().u, 0.0);
}

}  // namespace
}  // namespace hytrack
