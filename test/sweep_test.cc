// Sweeps: the grid is inclusive, results do not depend on the thread count, and a grid point
// equals the corresponding single run.

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/models/validation.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack {
namespace {

std::vector<SweepRow> Collect(const ScenarioDocument& doc, const SweepOptions& o, long first = 0,
                              long stride = 1) {
  std::vector<SweepRow> rows;
  RunSweep(doc, o, [&](const SweepRow& r) { rows.push_back(r); }, {}, first, stride);
  return rows;
}

SweepOptions SmallGrid(int threads) {
  SweepOptions o;
  o.axes = {SweepAxis::Parse("x1_0=0.5:3:3"), SweepAxis::Parse("x2_0=-2:10:4"),
            SweepAxis::Parse("gains.kd=0.4:0.6:2")};
  o.threads = threads;
  return o;
}

const char* kDoc = "t_end: 12\ngains: {P: synthesize}\ncontrollers: [pd, dissipative]\n";

TEST(SweepAxis, ParsesAndIsInclusiveOfBothEnds) {
  const SweepAxis a = SweepAxis::Parse("gains.kp=0.1:0.3:3");
  EXPECT_EQ(a.key, "gains.kp");
  EXPECT_EQ(a.n, 3);
  EXPECT_EQ(a.Value(0), 0.1);
  EXPECT_DOUBLE_EQ(a.Value(1), 0.2);
  EXPECT_EQ(a.Value(2), 0.3);  // exactly hi
  const SweepAxis b = SweepAxis::Parse("plant.restitution=0.7");
  EXPECT_EQ(b.n, 1);
  EXPECT_EQ(b.Value(0), 0.7);
  for (const char* bad : {"k=1:2", "k=1:2:0", "k=1:2:1.5", "k=a:2:3", "k=1:2:3:4", "k=1:nan:3", "k=2:3:1"}) {
    EXPECT_THROW(SweepAxis::Parse(bad), std::invalid_argument) << bad;
  }
}

TEST(Sweep, GridOrderFirstAxisSlowestWithSetColumns) {
  const SweepGrid grid(SmallGrid(1));
  EXPECT_EQ(grid.size(), 3 * 4 * 2);
  EXPECT_EQ(grid.Values(0), (std::vector<double>{0.5, -2.0, 0.4}));
  EXPECT_EQ(grid.Values(1), (std::vector<double>{0.5, -2.0, 0.6}));
  EXPECT_EQ(grid.Values(23), (std::vector<double>{3.0, 10.0, 0.6}));
  // x1_0 and x2_0 are the paper's names of q1_0 and v1_0.
  EXPECT_EQ(SweepCsvHeader(grid).substr(0, 60), "q1_0,v1_0,gains.kd,controller,status,converged,verdict,d_eps");
}

TEST(Sweep, ResultsDoNotDependOnThreadsOrSplitting) {
  const ScenarioDocument doc = ScenarioDocument::FromText(kDoc);
  const std::vector<SweepRow> one = Collect(doc, SmallGrid(1));
  const std::vector<SweepRow> two = Collect(doc, SmallGrid(2));
  const std::vector<SweepRow> four = Collect(doc, SmallGrid(4));
  ASSERT_EQ(one.size(), 48u);
  ASSERT_EQ(two.size(), one.size());
  ASSERT_EQ(four.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(SweepCsvLine(one[i]), SweepCsvLine(two[i]));
    EXPECT_EQ(SweepCsvLine(one[i]), SweepCsvLine(four[i]));
    EXPECT_EQ(one[i].point, static_cast<long>(i / 2));
  }
  // The split MPI uses (rank r of N takes r, r + N, …) gives the same rows.
  const std::vector<SweepRow> odd = Collect(doc, SmallGrid(2), 1, 2);
  ASSERT_EQ(odd.size(), 24u);
  for (std::size_t i = 0; i < odd.size(); ++i) {
    EXPECT_EQ(SweepCsvLine(odd[i]), SweepCsvLine(one[(2 * (i / 2) + 1) * 2 + i % 2]));
  }
}

// A grid point equals the single run of the scenario with those values (the sweep records no
// output grid; the trajectory does not depend on it).
TEST(Sweep, GridPointEqualsTheSingleRun) {
  const ScenarioDocument doc = ScenarioDocument::FromText(kDoc);
  const std::vector<SweepRow> rows = Collect(doc, SmallGrid(2));
  for (const SweepRow& row : {rows[13], rows[30], rows[47]}) {
    const Scenario s = doc.Build({{"x1_0", row.values[0]}, {"x2_0", row.values[1]},
                                  {"gains.kd", row.values[2]}});
    ASSERT_EQ(s.solver.output_dt, 0.01);
    for (const ControllerRun& run : RunComparison(s)) {
      if (run.spec.name != row.controller) continue;
      EXPECT_EQ(row.status, ToString(run.result.status));
      EXPECT_EQ(row.converged, run.evaluation.converged);
      EXPECT_EQ(row.d_eps_final, run.evaluation.d_eps_final);
      EXPECT_EQ(row.d_eps_initial, run.evaluation.d_eps_initial);
      EXPECT_EQ(row.plant_impact_count, run.evaluation.plant_impact_count);
      EXPECT_EQ(row.reference_impact_count, run.evaluation.reference_impact_count);
      EXPECT_EQ(row.e_euclid_final, run.evaluation.e_euclid_final);
      EXPECT_EQ(row.verdict, run.evaluation.verdict);
      EXPECT_EQ(row.missed_impacts, run.evaluation.missed_impacts);
    }
  }
}

TEST(Sweep, AnInvalidPointGivesRowsNotAnException) {
  SweepOptions o;
  o.axes = {SweepAxis::Parse("plant.restitution=0.5:1.5:3")};
  o.controllers = {"dissipative"};
  const std::vector<SweepRow> rows = Collect(ScenarioDocument::FromText("t_end: 4\n"), o);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NE(rows[0].status, "invalid_input");  // ε = 0.5
  EXPECT_NE(rows[1].status, "invalid_input");  // ε = 1, still in (0, 1]
  EXPECT_EQ(rows[2].status, "invalid_input");
  EXPECT_NE(rows[2].message.find("plant.restitution = 1.5"), std::string::npos) << rows[2].message;
}

TEST(Sweep, RejectsBadOptionsAndPropagatesSinkFailures) {
  const ScenarioDocument doc = ScenarioDocument::FromText("t_end: 2\n");
  SweepOptions o;
  o.threads = 0;
  EXPECT_THROW(Collect(doc, o), std::invalid_argument);
  o.threads = 1;
  o.controllers = {"lqr"};
  EXPECT_THROW(Collect(doc, o), std::invalid_argument);
  o.controllers = {};
  o.axes = {SweepAxis::Parse("gains.kp=1:2:2"), SweepAxis::Parse("gains.kp=1:3:2")};
  EXPECT_THROW(Collect(doc, o), std::invalid_argument);
  o.axes = {SweepAxis::Parse("x1_0=1:2:4")};
  o.threads = 2;
  EXPECT_THROW(RunSweep(doc, o, [](const SweepRow&) { throw std::runtime_error("disk full"); }),
               std::runtime_error);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// The verdict at t_end is what a run three times as long shows: "converged" or "converging" at
// 20 s exactly when the run to 60 s converges. At ε = 0.8 (G = 9.81, launch speed 4, the closed
// form) the mirror law's d_ε falls a hundredfold over the fit window with bumps where the impact
// times mismatch; the fit of its envelope reads through them.
TEST(SweepVerdict, AgreesWithARunThreeTimesAsLong) {
  const ScenarioDocument doc = ScenarioDocument::FromText(
      "plant: {restitution: 0.8, force: '-9.81'}\n"
      "bouncing_ball: {gravity: 9.81, restitution: 0.8, launch_speed: 4}\n"
      "reference: {source: analytic}\n"
      "controllers: [pd, ideal, dissipative]\n",
      "<eps 0.8>");
  std::mt19937 seed(7);
  std::uniform_real_distribution<double> position(0.0, 5.0), velocity(-5.0, 15.0);
  int decided = 0;
  for (int k = 0; k < 30; ++k) {
    const double x1 = position(seed), x2 = velocity(seed);
    std::map<std::string, std::string> verdict[2];
    for (int h = 0; h < 2; ++h) {
      SweepOptions o;
      o.axes = {SweepAxis::Parse("x1_0=" + FormatShortest(x1)), SweepAxis::Parse("x2_0=" + FormatShortest(x2)),
                SweepAxis::Parse(std::string("t_end=") + (h == 0 ? "20" : "60"))};
      for (const SweepRow& r : Collect(doc, o)) verdict[h][r.controller] = r.verdict;
    }
    for (const auto& [law, at_20] : verdict[0]) {
      const std::string& at_60 = verdict[1][law];
      const bool says = at_20 == "converged" || at_20 == "converging";
      EXPECT_EQ(says, at_60 == "converged") << law << " from (" << x1 << ", " << x2 << "): " << at_20 << " at 20 s, "
                                             << at_60 << " at 60 s";
      decided += at_20 == "converging";
    }
  }
  EXPECT_GT(decided, 0);  // the rate decided some verdicts
}

}  // namespace
}  // namespace hytrack
