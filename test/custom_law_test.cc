// A user's own law through the public registration API: registered by name it runs in the
// comparison and in sweeps, a law written as (12) reproduces the built-in law bit for bit, and
// the hysteresis example (examples/custom_controller) behaves as its thresholds say.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hysteresis_law.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/solver/hybrid_simulator.h"

namespace hytrack {
namespace {

// Law (12) written by a user: every hook forwards to the built-in class.
class UserTwelve final : public TrackingController {
 public:
  explicit UserTwelve(const ControllerGains& gains) : law_(gains, "user-twelve") {}
  std::string Name() const override { return "user-twelve"; }
  double Restitution() const override { return law_.Restitution(); }
  int NumSwitchingFunctions() const override { return law_.NumSwitchingFunctions(); }
  void SwitchingFunctions(double t, const State& r, const State& x, double* s) const override {
    law_.SwitchingFunctions(t, r, x, s);
  }
  bool SwitchingRates(double t, const State& r, const State& x, const State& dr, const State& dx,
                      double* s_dot) const override {
    return law_.SwitchingRates(t, r, x, dr, dx, s_dot);
  }
  int ModeFromSigns(const int* signs) const override { return law_.ModeFromSigns(signs); }
  bool Watches(int i, const int* signs) const override { return law_.Watches(i, signs); }
  bool IsAffine() const override { return true; }
  double Control(double t, const State& r, const State& x, const ModelTerms& m, int mode) const override {
    return law_.Control(t, r, x, m, mode);
  }

 private:
  DissipativeTrackingController law_;
};

void RegisterOnce() {
  static const bool done = [] {
    ControllerRegistry& registry = ControllerRegistry::Global();
    registry.Register("user-twelve", "law (12) written through the user API",
                      [](const ControllerGains& g) { return std::make_shared<UserTwelve>(g); });
    registry.Register("hysteresis-0", "the hysteresis example with eta = 0",
                      [](const ControllerGains& g) { return std::make_shared<HysteresisLaw>(g, 0.0); });
    registry.Register("hysteresis-10", "the hysteresis example with eta = 0.1",
                      [](const ControllerGains& g) { return std::make_shared<HysteresisLaw>(g, 0.1); });
    return true;
  }();
  (void)done;
}

TEST(CustomLaw, LawWrittenAsTwelveReproducesTheBuiltInBitForBit) {
  RegisterOnce();
  for (const State& x0 : {State(2.0, 10.0), State(1.0, -1.0), State(0.5, 3.0)}) {
    Scenario scenario = Scenario::Paper();
    scenario.x0 = x0;
    scenario.SelectControllers({"dissipative", "user-twelve"});
    const std::vector<ControllerRun> runs = RunComparison(scenario);
    ASSERT_EQ(runs.size(), 2u);
    const HybridArc& a = runs[0].result.arc;
    const HybridArc& b = runs[1].result.arc;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      ASSERT_EQ(a.samples[k].t, b.samples[k].t);
      ASSERT_EQ(a.samples[k].x, b.samples[k].x);
      ASSERT_EQ(a.samples[k].u, b.samples[k].u);
    }
    EXPECT_EQ(runs[0].evaluation.d_eps_final, runs[1].evaluation.d_eps_final);
    EXPECT_EQ(a.SlidingIntervals().size(), b.SlidingIntervals().size());
  }
}

// η = 0: the hysteresis law switches where (12) does (its leaving function is minus its entering
// one), so away from sliding motions (it gives no SwitchingRates) the runs agree to rounding.
TEST(CustomLaw, HysteresisWithoutBandSwitchesWhereTwelveDoes) {
  RegisterOnce();
  for (const State& x0 : {State(2.0, 10.0), State(0.5, 3.0), State(4.0, 12.0)}) {
    Scenario scenario = Scenario::Paper();
    scenario.x0 = x0;
    scenario.SelectControllers({"dissipative", "hysteresis-0"});
    const std::vector<ControllerRun> runs = RunComparison(scenario);
    ASSERT_TRUE(runs[1].result.ReachedEnd()) << runs[1].result.message;
    const std::vector<double> a = runs[0].result.arc.PlantImpactTimes();
    const std::vector<double> b = runs[1].result.arc.PlantImpactTimes();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-8) << k;
    EXPECT_NEAR(runs[0].evaluation.d_eps_final, runs[1].evaluation.d_eps_final, 1e-8);
  }
}

// From x(0) = (1, −1) law (12) slides on V_c = V_a. With a 10 % band the hysteresis law, which
// cannot slide (no SwitchingRates), does not chatter either: entering c needs V_c < 0.9 V_a and
// leaving it V_a < 0.9 V_c, so it switches a finite number of times and reaches the end.
TEST(CustomLaw, HysteresisBandAvoidsTheSlidingMotion) {
  RegisterOnce();
  Scenario scenario = Scenario::Paper();
  scenario.x0 = State(1.0, -1.0);
  scenario.SelectControllers({"dissipative", "hysteresis-10"});
  const std::vector<ControllerRun> runs = RunComparison(scenario);
  ASSERT_FALSE(runs[0].result.arc.SlidingIntervals().empty());
  ASSERT_TRUE(runs[1].result.ReachedEnd()) << runs[1].result.message;
  EXPECT_TRUE(runs[1].result.arc.SlidingIntervals().empty());
  EXPECT_LT(runs[1].result.arc.Count(EventKind::kModeSwitch), 50);
}

TEST(CustomLaw, RegisteredLawsRunInSweepsAndScenarioFiles) {
  RegisterOnce();
  const ScenarioDocument doc = ScenarioDocument::FromText("controllers: [hysteresis-10]\nt_end: 6\n");
  EXPECT_EQ(doc.Build().controllers.front().name, "hysteresis-10");
  SweepOptions options;
  options.axes = {SweepAxis::Parse("x1_0=1:2:2")};
  options.controllers = {"hysteresis-10", "user-twelve"};
  std::vector<SweepRow> rows;
  RunSweep(doc, options, [&](const SweepRow& row) { rows.push_back(row); });
  ASSERT_EQ(rows.size(), 4u);
  for (const SweepRow& row : rows) EXPECT_EQ(row.status, "reached_end") << row.controller << row.message;
  EXPECT_THROW(ControllerRegistry::Global().Register("user-twelve", "again",
                                                     [](const ControllerGains& g) {
                                                       return std::make_shared<UserTwelve>(g);
                                                     }),
               std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
