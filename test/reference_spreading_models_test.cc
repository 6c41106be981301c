// Reference spreading and the hybrid PD for n-DOF models against closed forms: the
// computed-torque error to the tracked flight obeys ë = −K_p e − K_d ė exactly, so a lagging
// plant's impact time is the root of ρ_ante(t) + e(t) with ρ_ante the reference's flight continued.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {
namespace {

// A unit mass under gravity above a stop at q = 0 (the paper's kind of plant as a linear model),
// a generated reference that impacts every 1.5 s at v⁻ = −10, gains with ë = −2e − 3ė.
std::string BouncingMass(const std::string& x0, const std::string& controllers) {
  return "name: rs\n"
         "model: {type: linear, M: [[1.0]], C: [[0.0]], K: [[0.0]], force: [-10.0], w: [1.0], c: 0.0, restitution: 0.5}\n"
         "reference: {q_impact: [0.0], v_pre: [-10.0], period: 1.5}\n" +
         x0 + "gains: {kp: 2, kd: 3}\ncontrollers: " + controllers + "\nt_end: 2.5\n";
}

// e(t) of ë = −2e − 3ė from e(0) = (e1, e2): A e^{−t} + B e^{−2t}.
Eigen::Vector2d ErrorAt(const Eigen::Vector2d& e0, double dt) {
  const double B = -(e0(0) + e0(1));
  const double A = e0(0) - B;
  return {A * std::exp(-dt) + B * std::exp(-2.0 * dt), -A * std::exp(-dt) - 2.0 * B * std::exp(-2.0 * dt)};
}

Scenario Load(const std::string& text, const std::string& source, const std::vector<ScenarioOverride>& o = {}) {
  return ScenarioDocument::FromText(text, source).Build(o);
}

SimulationResult RunLaw(const Scenario& s, const std::string& name) {
  return Simulator(s.solver).Simulate(s.MakeProblem(s.SpecFor(name)));
}

// The window of the spreading law `name` as the scenario builds it.
double WindowOf(const Scenario& s, const std::string& name) {
  for (const ControllerSpec& c : s.controllers) {
    if (c.name != name) continue;
    const auto law = MakeLaw(c, s.SetupFor(c));
    return dynamic_cast<const ReferenceSpreadingLaw&>(*law).options().extension.window;
  }
  ADD_FAILURE() << "no law " << name;
  return 0.0;
}

TEST(ReferenceSpreadingModels, OnTheReferenceTheInputIsTheFeedforward) {
  const Scenario s = Load(BouncingMass("", "[reference-spreading, hybrid-pd]"), "rs.yaml");
  for (const char* name : {"reference-spreading", "hybrid-pd"}) {
    const SimulationResult r = RunLaw(s, name);
    ASSERT_EQ(r.status, SimulationStatus::kReachedEnd) << r.message;
    for (const ArcSample& row : r.arc.samples) {
      if (row.j_r != row.j_x) continue;  // between the two copies' impacts of one t_k (rounding)
      EXPECT_EQ(row.mode, kSpreadNominal) << name << " t = " << row.t;
      EXPECT_NEAR((row.q - row.r_q).norm() + (row.v - row.r_v).norm(), 0.0, 1e-9) << row.t;
      const double phase = std::fmod(row.t, 1.5);
      if (std::min(phase, 1.5 - phase) < 1e-6) continue;
      EXPECT_NEAR((row.u - s.generated->Feedforward(row.t)).norm(), 0.0, 1e-9) << row.t;
    }
  }
}

// The plant starts 1 cm above the reference: the law tracks the flight continued past t = 1.5
// until the plant's own impact, which the closed-form error dynamics place exactly.
TEST(ReferenceSpreadingModels, LaggingPlantFollowsTheContinuedFlight) {
  const Scenario s =
      Load(BouncingMass("x0: {q: [0.01], v: [5.0]}\n", "[hybrid-pd]"), "rs.yaml");
  const SimulationResult r = RunLaw(s, "hybrid-pd");
  ASSERT_EQ(r.status, SimulationStatus::kReachedEnd) << r.message;
  const PeriodicImpactingReference& ref = *s.generated;
  const Eigen::Vector2d e0(0.01, 0.0);
  double tau = 1.5;
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd q, v, a;
    ref.EvaluateOnFlight(tau, 0, &q, &v, &a);
    const Eigen::Vector2d e = ErrorAt(e0, tau);
    tau -= (q(0) + e(0)) / (v(0) + e(1));
  }
  ASSERT_GT(tau, 1.5);
  std::vector<HybridEvent> log;
  for (const HybridEvent& e : r.arc.events) {
    if (e.kind == EventKind::kImpact || e.kind == EventKind::kModeSwitch) log.push_back(e);
  }
  // The mode changes with each impact (mode_before, mode_after of its event).
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(log[0].kind, EventKind::kImpact);
  EXPECT_EQ(log[0].copy, EventCopy::kReference);
  EXPECT_EQ(log[0].mode_after, kSpreadAnte);
  EXPECT_EQ(log[1].kind, EventKind::kImpact);
  EXPECT_EQ(log[1].copy, EventCopy::kPlant);
  EXPECT_NEAR(log[1].t, tau, 1e-9);
  EXPECT_EQ(log[1].mode_before, kSpreadAnte);
  EXPECT_EQ(log[1].mode_after, kSpreadNominal);
}

// The plant leads (v(0) = 4.5): its impact is detected d = 1 ms after it, the law then tracks
// the next flight run backwards until the reference's impact.
TEST(ReferenceSpreadingModels, DelayedDetectionSwitchesAtTheDetectionTime) {
  const Scenario s = Load(
      BouncingMass("x0: {q: [0.0], v: [4.5]}\n", "[{name: hybrid-pd, detection_delay: 0.001}]"), "rs.yaml");
  const SimulationResult r = RunLaw(s, "hybrid-pd");
  ASSERT_EQ(r.status, SimulationStatus::kReachedEnd) << r.message;
  std::vector<HybridEvent> log;
  for (const HybridEvent& e : r.arc.events) {
    if (e.kind == EventKind::kImpact || e.kind == EventKind::kModeSwitch) log.push_back(e);
  }
  ASSERT_GE(log.size(), 3u);
  EXPECT_EQ(log[0].copy, EventCopy::kPlant);
  EXPECT_LT(log[0].t, 1.5 - 0.001);
  EXPECT_EQ(log[0].mode_after, kSpreadNominal);  // not detected yet
  EXPECT_EQ(log[1].kind, EventKind::kModeSwitch);
  EXPECT_DOUBLE_EQ(log[1].t, log[0].t + 0.001);
  EXPECT_EQ(log[1].mode_after, kSpreadPost);
  EXPECT_EQ(log[2].copy, EventCopy::kReference);
  EXPECT_EQ(log[2].mode_before, kSpreadPost);
  EXPECT_EQ(log[2].mode_after, kSpreadNominal);
}

TEST(ReferenceSpreadingModels, OptionsAreCheckedWithTheKeyNamed) {
  // interim as --set writes it (a number), read as in 1-DOF scenarios.
  const Scenario s = Load(
      BouncingMass("", "[{name: hybrid-pd, interim: 1, window: 0.2}]"), "rs.yaml");
  ASSERT_TRUE(s.controllers.at(0).spreading.has_value());
  EXPECT_TRUE(s.controllers[0].spreading->interim);
  EXPECT_EQ(WindowOf(s, "hybrid-pd"), 0.2);
  // The extensions integrated from the reference's impact states, as for the 1-DOF plant.
  EXPECT_EQ(Load(BouncingMass("", "[{name: hybrid-pd, extension: integrated}]"), "rs.yaml")
                .controllers.at(0).spreading->extension.source,
            ExtensionSource::kIntegrated);
  try {
    Load(BouncingMass("", "[{name: hybrid-pd, window_fraction: 0.9}]"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controllers[0].window_fraction = 0.9"), std::string::npos) << e.what();
  }
  try {
    Load(BouncingMass("", "[{name: pd, detection_delay: 0.1}]"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("detection_delay"), std::string::npos) << e.what();
  }
}

TEST(ReferenceSpreadingModels, SetReachesAnEntryByTheLawsNameOrReplacesTheList) {
  const auto window_of = WindowOf;
  const std::string text = BouncingMass("", "[pd, {name: hybrid-pd, window: 0.2}, reference-spreading]");
  // By name, as by index: an entry written as a map, and one written as a bare name.
  const Scenario by_name = Load(
      text, "rs.yaml", {{"controllers.hybrid-pd.window", 0.3}, {"controllers.reference-spreading.window", 0.1}});
  const Scenario by_index =
      Load(text, "rs.yaml", {{"controllers.1.window", 0.3}, {"controllers.2.window", 0.1}});
  EXPECT_EQ(window_of(by_name, "hybrid-pd"), 0.3);
  EXPECT_EQ(window_of(by_name, "reference-spreading"), 0.1);
  EXPECT_EQ(window_of(by_index, "hybrid-pd"), 0.3);
  EXPECT_EQ(window_of(by_index, "reference-spreading"), 0.1);
  ASSERT_EQ(by_name.controllers.size(), 3u);
  EXPECT_EQ(by_name.controllers[2].name, "reference-spreading");
  try {
    Load(text, "rs.yaml", {{"controllers.ideal.window", 0.3}});
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("'ideal' is an index of the list (0 to 3 - 1) or the name of a law in it "
                                         "(pd, hybrid-pd, reference-spreading)"),
              std::string::npos)
        << e.what();
  }
  // The whole list, as Python's controllers= entries write it.
  const Scenario list = Load(
      text, "rs.yaml", {ScenarioOverride("controllers", "[\"dissipative\", {\"name\": \"hybrid-pd\", \"window\": 0.25}]")});
  ASSERT_EQ(list.controllers.size(), 2u);
  EXPECT_EQ(list.controllers[0].name, "dissipative");
  EXPECT_EQ(window_of(list, "hybrid-pd"), 0.25);
  try {
    Load(text, "rs.yaml", {ScenarioOverride("controllers", "[{name: hybrid-pd, window: -1}]")});
    FAIL() << "accepted";
  } catch (const ScenarioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("controllers[0].window = -1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("set on the command line"), std::string::npos) << e.what();
  }
  try {
    Load(text, "rs.yaml", {ScenarioOverride("controllers", "pd")});
    FAIL() << "accepted";
  } catch (const ScenarioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("a non-empty list of laws"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hytrack
