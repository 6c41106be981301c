// ArcRecorder: the output grid t0 + k·output_dt from output_from to t_end, rows from the
// integrator's dense output, rows to an observer instead of the arc, and each row's u and λ.

#include "hytrack/solver/arc_recorder.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "hytrack/models/force.h"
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
  using Model = ClosedLoopModel<1>;
  using Recorder = ArcRecorder<1>;
  ArcRecorderTest()
      : scenario_(Scenario::Paper()), problem_(scenario_.MakeProblem(scenario_.SpecFor("pd"))) {
    zero_.r_q = zero_.r_v = zero_.r_a = zero_.q = zero_.v = Model::Vec::Zero(1);
  }
  // The copies at (r, x).
  static Model::Copies At(const State& r, const State& x) {
    Model::Copies c;
    c.r_q = Model::Vec::Constant(1, r(0));
    c.r_v = Model::Vec::Constant(1, r(1));
    c.r_a = Model::Vec::Zero(1);
    c.q = Model::Vec::Constant(1, x(0));
    c.v = Model::Vec::Constant(1, x(1));
    return c;
  }
  Scenario scenario_;
  HybridProblem problem_;  // integrated reference: the integrator's state is (r, x)
  Model::Copies zero_;
};

TEST_F(ArcRecorderTest, GridStartsAtOutputFromAndStopsAtTheHorizon) {
  SimulatorOptions o;
  o.output_dt = 0.25;
  o.output_from = 0.6;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Recorder recorder(problem_, o, model, nullptr, &result);
  const HybridArc& arc = result.arc;
  EXPECT_FALSE(recorder.GridCovers(0.5));
  EXPECT_TRUE(recorder.GridCovers(0.6));
  const LinearDense dense;
  recorder.GridUpTo(1.0, 1, 2, &zero_, &dense);
  ASSERT_EQ(arc.samples.size(), 2u);  // 0.75 and 1.0: k = ceil(0.6 / 0.25) = 3 first
  EXPECT_DOUBLE_EQ(arc.samples[0].t, 0.75);
  EXPECT_DOUBLE_EQ(arc.samples[1].t, 1.0);
  EXPECT_EQ(arc.samples[0].j_r, 1);
  EXPECT_EQ(arc.samples[0].j_x, 2);
  EXPECT_EQ(arc.samples[0].kind, SampleKind::kGrid);
  EXPECT_DOUBLE_EQ(arc.samples[1].r_v(0), 2.0);  // y(1) = (1, 2, 3, 4) = (r, x)
  EXPECT_DOUBLE_EQ(arc.samples[1].v(0), 4.0);
  EXPECT_TRUE(recorder.LastRowAt(1.0));
  recorder.GridUpTo(1.0, 1, 2, &zero_, &dense);  // nothing twice
  EXPECT_EQ(arc.samples.size(), 2u);
  // Up to t_end = 30 and no further: 1.25 … 30 is 116 more rows.
  recorder.GridUpTo(40.0, 1, 2, &zero_, &dense);
  EXPECT_EQ(arc.samples.size(), 2u + 116u);
  EXPECT_DOUBLE_EQ(arc.samples.back().t, problem_.t_end);
}

TEST_F(ArcRecorderTest, NoGridWithoutOutputStep) {
  SimulatorOptions o;
  o.output_dt = 0.0;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Recorder recorder(problem_, o, model, nullptr, &result);
  EXPECT_FALSE(recorder.GridCovers(0.0));
  recorder.GridUpTo(10.0, 0, 0, &zero_, nullptr);
  EXPECT_TRUE(result.arc.samples.empty());
  EXPECT_FALSE(recorder.LastRowAt(0.0));
}

TEST_F(ArcRecorderTest, WithoutAnIntegratorTheGridHoldsTheGivenState) {
  SimulatorOptions o;
  o.output_dt = 0.5;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Recorder recorder(problem_, o, model, nullptr, &result);
  Model::Copies c = At(State(problem_.r_q0(0), problem_.r_v0(0)), State(problem_.q0(0), problem_.v0(0)));
  recorder.GridUpTo(0.0, 0, 0, &c, nullptr);
  ASSERT_EQ(result.arc.samples.size(), 1u);
  EXPECT_EQ(result.arc.samples[0].q, problem_.q0);
  EXPECT_EQ(result.arc.samples[0].v, problem_.v0);
}

TEST_F(ArcRecorderTest, FailingDenseOutputThrows) {
  SimulatorOptions o;
  o.output_dt = 50.0;  // grid times 0, 50, 100 lie in the dense output's [0, 100] ...
  problem_.t_end = 200.0;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Recorder recorder(problem_, o, model, nullptr, &result);
  const LinearDense dense;
  EXPECT_THROW(recorder.GridUpTo(150.0, 0, 0, &zero_, &dense),
               std::runtime_error);  // ... 150 lies outside the dense output's [0, 100]
}

TEST_F(ArcRecorderTest, AnObserverGetsTheRowsAndEventsInsteadOfTheArc) {
  SimulatorOptions o;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Rows rows;
  Recorder recorder(problem_, o, model, &rows, &result);
  Model::Copies c = At(State(0.0, 5.0), State(2.0, 10.0));
  recorder.Record(0.0, 0, 0, &c, SampleKind::kStart);
  HybridEvent e;
  e.t = 3.0;
  recorder.Log(e);
  EXPECT_TRUE(result.arc.samples.empty());
  EXPECT_TRUE(result.arc.events.empty());
  ASSERT_EQ(rows.samples.size(), 1u);
  ASSERT_EQ(rows.events.size(), 1u);
  EXPECT_EQ(rows.samples[0].kind, SampleKind::kStart);
  EXPECT_EQ(rows.events[0].t, 3.0);
}

// u is the closed loop's input in the phase; λ of (2) is max(0, −(f + u)) only in contact. At
// x = (0, 0) below a reference at (1, 0.5) on the rising piece of (14) (u_ff = (1 − ε²) G = 7.5,
// r̈ = −2.5) the PD asks u = r̈ − k_p (x1 − r1) − k_d (x2 − r2) − f = −2.5 + 0.2 + 0.2 + 10 = 7.9:
// f = −G = −10 outweighs it, so a plant in contact is held with λ = −(f + u) = 2.1.
TEST_F(ArcRecorderTest, RowsCarryTheInputAndTheContactForce) {
  SimulatorOptions o;
  Model model(problem_, o, nullptr);
  SimulationResult result;
  Recorder recorder(problem_, o, model, nullptr, &result);
  Model::Copies c = At(State(1.0, 0.5), State(0.0, 0.0));
  recorder.Record(0.5, 0, 0, &c, SampleKind::kGrid);
  model.phase().contact = true;
  recorder.Record(0.5, 0, 0, &c, SampleKind::kGrid);
  const HybridArc& arc = result.arc;
  ASSERT_EQ(arc.samples.size(), 2u);
  EXPECT_NEAR(arc.samples[0].u(0), 7.9, 1e-14);
  EXPECT_EQ(arc.samples[0].lambda, 0.0);  // free: no contact force
  EXPECT_NEAR(arc.samples[1].lambda, 2.1, 1e-14);
  o.record_inputs = false;
  Recorder bare(problem_, o, model, nullptr, &result);
  bare.Record(0.5, 0, 0, &c, SampleKind::kGrid);
  EXPECT_EQ(result.arc.samples.back().u(0), 0.0);
}

}  // namespace
}  // namespace hytrack
