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
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

// Law (12) written by a user: every hook forwards to the built-in class.
class UserTwelve final : public TrackingLaw {
 public:
  explicit UserTwelve(const LawSetup& setup)
      : law_(setup.gains, ImpactLinearization::At(*setup.model, setup.q_impact), "user-twelve") {}
  std::string Name() const override { return "user-twelve"; }
  double Restitution() const override { return law_.Restitution(); }
  int NumSwitchingFunctions() const override { return law_.NumSwitchingFunctions(); }
  void SwitchingFunctions(const LawInput& in, double* s) const override { law_.SwitchingFunctions(in, s); }
  bool SwitchingRates(const LawInput& in, const ConstVectorRef& a, double* s_dot) const override {
    return law_.SwitchingRates(in, a, s_dot);
  }
  int ModeFromSigns(const int* signs) const override { return law_.ModeFromSigns(signs); }
  bool Watches(int i, const int* signs) const override { return law_.Watches(i, signs); }
  bool IsAffine() const override { return true; }
  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override {
    law_.Control(in, mode, u);
  }

 private:
  DissipativeTrackingLaw law_;
};

void RegisterOnce() {
  static const bool done = [] {
    ControllerRegistry& registry = ControllerRegistry::Global();
    registry.Register("user-twelve", "law (12) written through the user API",
                      [](const LawSetup& s) { return std::make_shared<UserTwelve>(s); });
    registry.Register("hysteresis-0", "the hysteresis example with eta = 0",
                      [](const LawSetup& s) { return std::make_shared<HysteresisLaw>(s, 0.0); });
    registry.Register("hysteresis-10", "the hysteresis example with eta = 0.1",
                      [](const LawSetup& s) { return std::make_shared<HysteresisLaw>(s, 0.1); });
    return true;
  }();
  (void)done;
}

TEST(CustomLaw, LawWrittenAsTwelveReproducesTheBuiltInBitForBit) {
  RegisterOnce();
  for (const State& x0 : {State(2.0, 10.0), State(1.0, -1.0), State(0.5, 3.0)}) {
    Scenario scenario = Scenario::Paper();
    testing::SetX0(&scenario, x0);
    scenario.SelectControllers({"dissipative", "user-twelve"});
    const std::vector<ControllerRun> runs = RunComparison(scenario);
    ASSERT_EQ(runs.size(), 2u);
    const HybridArc& a = runs[0].result.arc;
    const HybridArc& b = runs[1].result.arc;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      ASSERT_EQ(a.samples[k].t, b.samples[k].t);
      ASSERT_EQ(a.samples[k].q, b.samples[k].q);
      ASSERT_EQ(a.samples[k].v, b.samples[k].v);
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
    testing::SetX0(&scenario, x0);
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
  testing::SetX0(&scenario, State(1.0, -1.0));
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
                                                     [](const LawSetup& s) {
                                                       return std::make_shared<UserTwelve>(s);
                                                     }),
               std::invalid_argument);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

const char* kTwelveAsText = R"yaml(
controllers:
  - dissipative
  - name: twelve-as-text
    type: expression
    switching: ["r2", "Vb - Va", "Vc - Va"]
    modes:
      - {signs: ["++*", "-*+"], control: "-f_x + (u_ff + f_r) - kp*(x1 - r1) - kd*(x2 - r2)"}
      - {signs: "+-*", control: "-f_x - (u_ff + f_r)/eps - kp*(x1 + r1/eps) - kd*(x2 + r2/eps)"}
      - {signs: "-*-", control: "-f_x - eps*(u_ff + f_r) - kp*(x1 + eps*r1) - kd*(x2 + eps*r2)"}
)yaml";

// (12) written as text in a scenario file matches the built-in law to the integrator's tolerance
// (muparser sums in another order, and CVODE at atol = 1e-10 carries that rounding), on starts
// where (12) does not slide (the text law gives no SwitchingRates).
TEST(ExpressionLaw, LawTwelveAsTextMatchesTheBuiltInToRounding) {
  for (const State& x0 : {State(2.0, 10.0), State(0.5, 3.0), State(4.0, 12.0)}) {
    Scenario scenario = ScenarioDocument::FromText(kTwelveAsText, "text.yaml").Build();
    testing::SetX0(&scenario, x0);
    const std::vector<ControllerRun> runs = RunComparison(scenario);
    ASSERT_TRUE(runs[1].result.ReachedEnd()) << runs[1].result.message;
    const std::vector<double> a = runs[0].result.arc.PlantImpactTimes();
    const std::vector<double> b = runs[1].result.arc.PlantImpactTimes();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-9) << k;
    EXPECT_NEAR(runs[0].evaluation.d_eps_final, runs[1].evaluation.d_eps_final, 1e-9);
    EXPECT_EQ(runs[0].result.arc.Count(EventKind::kModeSwitch), runs[1].result.arc.Count(EventKind::kModeSwitch));
  }
}

std::string ErrorOfLaw(const std::string& law) {
  try {
    ScenarioDocument::FromText("controllers:\n  - " + law + "\n", "bad.yaml").Build();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ExpressionLaw, BadDefinitionsNameTheLaw) {
  const std::string arity = ErrorOfLaw("{name: mine, type: expression, switching: [x1], modes: [{signs: '++', control: '0'}]}");
  EXPECT_NE(arity.find("law 'mine'"), std::string::npos) << arity;
  EXPECT_NE(arity.find("per switching function"), std::string::npos) << arity;
  const std::string uncovered = ErrorOfLaw("{name: mine, type: expression, switching: [x1], modes: [{signs: '+', control: '0'}]}");
  EXPECT_NE(uncovered.find("no mode for the signs '-'"), std::string::npos) << uncovered;
  const std::string parse = ErrorOfLaw("{name: mine, type: expression, switching: [x1], modes: [{signs: '*', control: '1 +* x3'}]}");
  EXPECT_NE(parse.find("law 'mine'"), std::string::npos) << parse;
  EXPECT_NE(parse.find("modes[0].control"), std::string::npos) << parse;
  const std::string taken = ErrorOfLaw("{name: pd, type: expression, modes: [{signs: '', control: '0'}]}");
  EXPECT_NE(taken.find("a name of its own"), std::string::npos) << taken;
  // A control that is not finite (sqrt of a negative: x1(0) = 2) ends the run with
  // model_failure naming the law.
  Scenario s = ScenarioDocument::FromText(
      "controllers: [{name: blows-up, type: expression, modes: [{signs: '', control: 'sqrt(x1 - 3)'}]}]\n",
      "blow.yaml").Build();
  const SimulationResult res = Simulator(s.solver).Simulate(s.MakeProblem(s.controllers.front()));
  EXPECT_EQ(res.status, SimulationStatus::kModelFailure);
  EXPECT_NE(res.message.find("law 'blows-up'"), std::string::npos) << res.message;
}

}  // namespace
}  // namespace hytrack
