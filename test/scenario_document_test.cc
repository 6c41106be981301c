// Scenario files: every documented key reaches the Scenario, the examples reproduce the paper
// (against Scenario::Paper() and the closed form (15)), and every kind of bad input is rejected
// with the key, the value, the rule and the line.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/theorem_two_conditions.h"
#include "hytrack/models/expression_force.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {
namespace {

const std::string kExamples = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/";

// The 1-DOF plant, its reference and the states of a `plant:` scenario.
const OneDofPlant& PlantOf(const Scenario& s) { return dynamic_cast<const OneDofPlant&>(*s.model); }
const OneDofReference& ReferenceOf(const Scenario& s) { return dynamic_cast<const OneDofReference&>(*s.reference); }
State X0(const Scenario& s) { return State(s.q0(0), s.v0(0)); }
State R0(const Scenario& s) { return State(s.r_q0(0), s.r_v0(0)); }

Scenario FromText(const std::string& text, const std::vector<ScenarioOverride>& o = {}) {
  return ScenarioDocument::FromText(text, "test.yaml").Build(o);
}

// The error a text gives; fails the test when it is accepted.
ScenarioFileError ErrorOf(const std::string& text, const std::vector<ScenarioOverride>& o = {}) {
  try {
    FromText(text, o);
  } catch (const ScenarioFileError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return ScenarioFileError("", "", 0);
}

TEST(ScenarioDocument, EmptyDocumentIsThePaperScenario) {
  const Scenario a = FromText("");
  const Scenario b = Scenario::Paper();
  EXPECT_EQ(a.name, "test");  // an unnamed file is named by its stem
  EXPECT_EQ(ScenarioDocument::FromText("", "(embedded paper scenario)").Build().name, b.name);
  EXPECT_EQ(PlantOf(a).restitution(), PlantOf(b).restitution());
  EXPECT_EQ(R0(a), R0(b));
  EXPECT_EQ(X0(a), X0(b));
  EXPECT_EQ(a.t_end, b.t_end);
  EXPECT_EQ(a.solver.output_dt, b.solver.output_dt);
  EXPECT_EQ(a.evaluation_P, b.evaluation_P);
  ASSERT_EQ(a.controllers.size(), b.controllers.size());
  for (std::size_t i = 0; i < a.controllers.size(); ++i) {
    EXPECT_EQ(a.controllers[i].name, b.controllers[i].name);
    EXPECT_EQ(a.controllers[i].gains.P, b.controllers[i].gains.P);
    EXPECT_EQ(a.controllers[i].gains.restitution, b.controllers[i].gains.restitution);
  }
}

// paper.yaml writes every key out; its runs are bit-identical to the embedded default's.
TEST(ScenarioDocument, PaperYamlReproducesTheEmbeddedDefaultExactly) {
  const std::vector<ControllerRun> file = RunComparison(LoadScenarioFile(kExamples + "paper.yaml"));
  const std::vector<ControllerRun> embedded = RunComparison(Scenario::Paper());
  ASSERT_EQ(file.size(), embedded.size());
  for (std::size_t i = 0; i < file.size(); ++i) {
    EXPECT_EQ(file[i].spec.name, embedded[i].spec.name);
    EXPECT_EQ(file[i].evaluation.d_eps_final, embedded[i].evaluation.d_eps_final);
    EXPECT_EQ(file[i].evaluation.plant_impacts, embedded[i].evaluation.plant_impacts);
    EXPECT_EQ(file[i].result.arc.samples.size(), embedded[i].result.arc.samples.size());
  }
}

// The feedforward (14) written as a piecewise expression with periodic breakpoints gives the
// reference (15): impact times 3k to the integrated reference's known drift (3.4e-8 s at 30 s).
TEST(ScenarioDocument, ExpressionFeedforwardReproducesTheClosedForm) {
  const Scenario s = LoadScenarioFile(kExamples + "paper-expressions.yaml");
  const SimulationResult r = Simulator(s.solver).Simulate(s.MakeProblem(s.controllers.front()));
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  const std::vector<double> impacts = r.arc.ReferenceImpactTimes();
  ASSERT_EQ(impacts.size(), 9u);  // t = 3, 6, …, 27; the tenth at exactly 30 is the horizon
  for (std::size_t k = 0; k < impacts.size(); ++k) EXPECT_NEAR(impacts[k], 3.0 * (k + 1), 1e-7);
  const Scenario paper = Scenario::Paper();
  const SimulationResult p = Simulator(paper.solver).Simulate(paper.MakeProblem(paper.controllers.back()));
  EXPECT_NEAR(r.arc.samples.back().q(0), p.arc.samples.back().q(0), 1e-6);
}

TEST(ScenarioDocument, EveryDocumentedKeyReachesTheScenario) {
  const Scenario s = FromText(R"Y(
name: all-keys
description: every key
constants: {k: 4, c: 0.5}
bouncing_ball: {gravity: 9.5, restitution: 0.6, launch_speed: 4}
plant:
  restitution: 0.6
  force: {type: standard, constant: -9.5, stiffness: 2, rest_position: 0.3, damping: 0.1,
          amplitude: 1.5, frequency: 2, phase: 0.25}
reference:
  source: analytic
  closed_form: bouncing_ball
  feedforward: {type: bouncing_ball}
  r0: [0, 4]
x0: [1, 2]
t0: 0.5
t_end: 12
solver:
  method: bdf
  rtol: 1.0e-8
  atol: 1.0e-9
  max_step: 0.5
  min_step: 1.0e-14
  max_steps: 1000
  output_dt: 0.02
  max_events: 77
  zeno_height: 1.0e-5
  chattering_switches: 9
  chattering_window: 1.0e-8
gains: {kp: 0.3, kd: 0.7, P: synthesize, Q: [[1, 0], [0, 2]], restitution: 0.6}
controllers:
  - pd
  - {name: dissipative, kp: 0.5, restitution: 0.55}
evaluation: {P: [[2, 1], [1, 3]]}
)Y");
  EXPECT_EQ(s.name, "all-keys");
  EXPECT_EQ(PlantOf(s).restitution(), 0.6);
  const auto* f = dynamic_cast<const StandardForce*>(&PlantOf(s).force());
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->parameters().constant, -9.5);
  EXPECT_EQ(f->parameters().stiffness, 2.0);
  EXPECT_EQ(f->parameters().rest_position, 0.3);
  EXPECT_EQ(f->parameters().damping, 0.1);
  EXPECT_EQ(f->parameters().amplitude, 1.5);
  EXPECT_EQ(f->parameters().frequency, 2.0);
  EXPECT_EQ(f->parameters().phase, 0.25);
  ASSERT_TRUE(s.bouncing_ball.has_value());
  EXPECT_EQ(s.bouncing_ball->gravity, 9.5);
  EXPECT_EQ(s.bouncing_ball->launch_speed, 4.0);
  EXPECT_EQ(s.reference_source, ReferenceSource::kClosedForm);
  ASSERT_TRUE(s.reference->HasClosedForm());
  EXPECT_EQ(R0(s), State(0.0, 4.0));
  EXPECT_EQ(X0(s), State(1.0, 2.0));
  EXPECT_EQ(s.t0, 0.5);
  EXPECT_EQ(s.t_end, 12.0);
  EXPECT_EQ(s.solver.method, IntegrationMethod::kBdf);
  EXPECT_EQ(s.solver.rtol, 1e-8);
  EXPECT_EQ(s.solver.atol, 1e-9);
  EXPECT_EQ(s.solver.max_step, 0.5);
  EXPECT_EQ(s.solver.min_step, 1e-14);
  EXPECT_EQ(s.solver.max_steps, 1000);
  EXPECT_EQ(s.solver.output_dt, 0.02);
  EXPECT_EQ(s.solver.max_events, 77);
  EXPECT_EQ(s.solver.zeno_height, 1e-5);
  EXPECT_EQ(s.solver.chattering_switches, 9);
  EXPECT_EQ(s.solver.chattering_window, 1e-8);
  ASSERT_EQ(s.controllers.size(), 2u);
  const Eigen::Matrix2d Q = (Eigen::Matrix2d() << 1, 0, 0, 2).finished();
  EXPECT_EQ(s.controllers[0].name, "pd");
  EXPECT_EQ(s.controllers[0].gains.kp(0, 0), 0.3);
  EXPECT_EQ(s.controllers[0].gains.kd(0, 0), 0.7);
  EXPECT_TRUE(s.controllers[0].gains.P.isApprox(SynthesizeLyapunovMatrix(0.3, 0.7, Q), 1e-14));
  EXPECT_EQ(s.controllers[1].name, "dissipative");
  EXPECT_EQ(s.controllers[1].gains.kp(0, 0), 0.5);  // its own
  EXPECT_EQ(s.controllers[1].gains.kd(0, 0), 0.7);  // the shared one
  EXPECT_EQ(s.controllers[1].gains.restitution, 0.55);
  // "synthesize" uses the controller's own k_p: Theorem 2's LMI holds for its gains.
  EXPECT_TRUE(s.controllers[1].gains.P.isApprox(SynthesizeLyapunovMatrix(0.5, 0.7, Q), 1e-14));
  EXPECT_TRUE(CheckTheoremTwo(s.controllers[1].gains.P, 0.5, 0.7).Holds());
  EXPECT_EQ(s.evaluation_P, (Eigen::Matrix2d() << 2, 1, 1, 3).finished());
}

TEST(ScenarioDocument, SynthesizeWithTheDefaultQGivesThePapersP) {
  const Scenario s = FromText("gains: {P: synthesize}\ncontrollers: [dissipative]\n");
  EXPECT_TRUE(s.controllers[0].gains.P.isApprox(Scenario::Paper().evaluation_P, 1e-12));
}

TEST(ScenarioDocument, ExpressionForcesAndConstants) {
  const Scenario s = FromText(R"Y(
constants: {k: 4, A: 3}
plant: {restitution: 0.7, force: "-k*(x1 - 0.5) - 0.1*x2 + A*cos(2*t)"}
reference: {feedforward: "0.5*sin(t)", r0: [1, 0]}
)Y");
  EXPECT_DOUBLE_EQ(PlantOf(s).force().Value(0.3, 0.2, -1.0, 0), -4.0 * (0.2 - 0.5) + 0.1 + 3.0 * std::cos(0.6));
  EXPECT_DOUBLE_EQ(ReferenceOf(s).FeedforwardValue(1.0, 0), 0.5 * std::sin(1.0));
  EXPECT_FALSE(s.reference->HasClosedForm());  // no closed form unless declared
  EXPECT_EQ(R0(s), State(1.0, 0.0));
  // A bare number is a constant force.
  EXPECT_EQ(PlantOf(FromText("plant: {force: -3}")).force().Value(0, 1, 1, 0), -3.0);
}

TEST(BreakpointSchedule, PeriodicTimesPiecesAndTau) {
  const ExpressionForce f("piece + tau/10", {}, BreakpointSchedule{{0.0, 2.0}, 3.0});
  EXPECT_EQ(f.NextBreakpoint(-1.0), 0.0);
  EXPECT_EQ(f.NextBreakpoint(0.0), 2.0);
  EXPECT_EQ(f.NextBreakpoint(2.0), 3.0);
  EXPECT_EQ(f.NextBreakpoint(29.5), 30.0);
  EXPECT_EQ(f.Piece(0.0, 2.0), 1);
  EXPECT_EQ(f.Piece(2.0, 3.0), 2);
  EXPECT_EQ(f.Piece(3.0, 5.0), 3);
  // Every breakpoint the simulator stops at (Next) starts the next piece (Piece), bit for bit.
  double t = 0.0;
  for (int k = 1; k < 200; ++k) {
    EXPECT_EQ(f.Piece(t, f.NextBreakpoint(t)), k) << t;
    t = f.NextBreakpoint(t);
  }
  // tau counts from the piece's start, also a little past its end.
  EXPECT_DOUBLE_EQ(f.Value(5.5, 0, 0, 4), 4.0 + 0.05);
  EXPECT_DOUBLE_EQ(f.Value(6.01, 0, 0, 4), 4.0 + 0.101);
  EXPECT_DOUBLE_EQ(ExpressionForce("mod(-1, 3) + floor(2.5) + ceil(2.5)").Value(0, 0, 0, 0), 2.0 + 2.0 + 3.0);
}

TEST(ScenarioDocument, OverridesReplaceOrAddKeys) {
  const std::string text = "gains: {P: synthesize}\ncontrollers: [pd, {name: dissipative, kd: 0.8}]\n";
  const Scenario s = FromText(text, {{"gains.kp", 0.5},
                                     {"controllers.dissipative.restitution", 0.4},
                                     {"plant.restitution", 0.4},
                                     {"x1_0", 3.0},
                                     {"solver.rtol", 1e-9},
                                     {"constants.q", 2.0}});
  EXPECT_EQ(s.controllers[0].gains.kp(0, 0), 0.5);
  EXPECT_EQ(s.controllers[1].gains.kp(0, 0), 0.5);
  EXPECT_EQ(s.controllers[1].gains.kd(0, 0), 0.8);
  EXPECT_EQ(s.controllers[1].gains.restitution, 0.4);
  EXPECT_EQ(s.controllers[0].gains.restitution, 0.4);  // follows the plant's ε by default
  EXPECT_TRUE(s.controllers[1].gains.P.isApprox(
      SynthesizeLyapunovMatrix(0.5, 0.8, 0.5 * Eigen::Matrix2d::Identity()), 1e-14));
  EXPECT_EQ(PlantOf(s).restitution(), 0.4);
  EXPECT_EQ(X0(s), State(3.0, 10.0));
  EXPECT_EQ(s.solver.rtol, 1e-9);
  // Overrides act on a copy: the document is unchanged.
  EXPECT_EQ(X0(ScenarioDocument::FromText(text).Build()), State(2.0, 10.0));
}

struct BadInput {
  const char* text;
  const char* key;   // ScenarioFileError::key()
  int line;          // 0 when not from the file
  const char* says;  // part of what()
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.key << " @" << b.line; }

class RejectedInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RejectedInput, NamesKeyValueRuleAndLine) {
  const BadInput& b = GetParam();
  const ScenarioFileError e = ErrorOf(b.text);
  EXPECT_EQ(e.key(), b.key) << e.what();
  EXPECT_EQ(e.line(), b.line) << e.what();
  EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
  if (b.line > 0) {
    EXPECT_EQ(std::string(e.what()).rfind("test.yaml:" + std::to_string(b.line) + ":", 0), 0u) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryKind, RejectedInput,
    ::testing::Values(
        BadInput{"t_end: 30\nsolvr: {}\n", "solvr", 2, "a known key"},
        BadInput{"solver:\n  rtol: 1e-9\n  tol: 1\n", "solver.tol", 3, "a known key (atol,"},
        BadInput{"plant:\n  restitution: 1.5\n", "plant.restitution", 2, "= 1.5. Violated constraint: 0 < restitution <= 1"},
        BadInput{"plant:\n  restitution: zero\n", "plant.restitution", 2, "'zero'. Violated constraint: a number"},
        BadInput{"t_end: .nan\n", "t_end", 1, "finite"},
        BadInput{"t_end: .inf\n", "t_end", 1, "finite"},
        BadInput{"t_end: -1\n", "t_end", 1, "t_end > t0"},
        BadInput{"x0: [-0.5, 1]\n", "x0", 1, "x0[0] >= 0"},
        BadInput{"x0: [1, 2, 3]\n", "x0", 1, "a list of 2 numbers [position, velocity] (it has 3)"},
        BadInput{"solver:\n  rtol: -1e-9\n", "solver.rtol", 2, "-1e-09"},
        BadInput{"solver:\n  output_dt: -0.1\n", "solver.output_dt", 2, "output_dt"},
        BadInput{"solver:\n  max_steps: 2.5\n", "solver.max_steps", 2, "an integer"},
        BadInput{"solver:\n  method: rk4\n", "solver.method", 2, "one of adams, bdf, affine"},
        BadInput{"reference:\n  source: analytic\nsolver:\n  method: affine\n", "solver.method", 4,
                 "= affine. Violated constraint: the model is affine and time-invariant between events; here the reference is analytic"},
        BadInput{"plant:\n  force: '-10 + 0*t'\nsolver:\n  method: affine\n", "solver.method", 4,
                 "here the model 'plant (1): expression '-10 + 0*t', restitution 0.5' is not. Use adams or bdf."},
        BadInput{"gains:\n  kp: 0\n", "gains.kp", 2, "kp"},
        BadInput{"gains:\n  kd: -1\n", "gains.kd", 2, "kd"},
        BadInput{"gains:\n  restitution: 0\n", "gains.restitution", 2, "restitution"},
        BadInput{"gains:\n  P: [[1, 2], [2, 1]]\n", "gains.P", 2, "positive definite"},
        BadInput{"gains:\n  P: [[1, 0.5], [0, 1]]\n", "gains.P", 2, "symmetric"},
        BadInput{"gains:\n  P: [1, 2]\n", "gains.P[0]", 2, "a row of 2 numbers (a 2 x 2 matrix)"},
        BadInput{"controllers: [pd, lqr]\n", "controllers[1]", 1, "one of pd, ideal, dissipative"},
        BadInput{"controllers: []\n", "controllers", 1, "non-empty"},
        BadInput{"controllers:\n  - {kp: 1}\n", "controllers[0].name", 2, "every controller has a name"},
        BadInput{"controllers:\n  - {name: pd, gain: 1}\n", "controllers[0].gain", 2, "a known key"},
        BadInput{"plant:\n  force: \"-10 + \"\n", "plant.force", 2, "a valid expression"},
        BadInput{"plant:\n  force: \"-g\"\n", "plant.force", 2, "a valid expression"},
        BadInput{"plant:\n  force: {type: spring}\n", "plant.force.type", 2, "one of standard, expression, zero"},
        BadInput{"plant:\n  force: {type: standard, stiffness: -1}\n", "plant.force.stiffness", 2, "stiffness"},
        BadInput{"plant:\n  force: {type: bouncing_ball}\n", "plant.force.type", 2, "a feedforward type"},
        BadInput{"reference:\n  feedforward: \"x1\"\n  r0: [0, 1]\n", "reference.feedforward", 2, "not x1, x2"},
        BadInput{"reference:\n  feedforward: {type: expression, expression: \"1\", breakpoints: [2, 1]}\n  r0: [0, 1]\n",
                 "reference.feedforward.breakpoints", 2, "strictly increasing"},
        BadInput{"reference:\n  feedforward: {type: expression, expression: \"1\", breakpoints: [4], period: 3}\n  r0: [0, 1]\n",
                 "reference.feedforward.breakpoints", 2, "inside [0, period)"},
        BadInput{"reference:\n  feedforward: {type: zero}\n", "reference.r0", 2, "given when there is no closed-form"},
        BadInput{"reference:\n  source: analytic\n  closed_form: none\n  r0: [0, 1]\n", "reference.source", 2, "a closed form is given"},
        BadInput{"reference:\n  closed_form: spline\n", "reference.closed_form", 2, "one of none, bouncing_ball"},
        BadInput{"reference:\n  r0: [-1, 0]\n", "reference.r0", 2, "r0[0] >= 0"},
        BadInput{"constants: {t: 1}\n", "constants.t", 1, "not one of t, x1, x2"},
        BadInput{"constants: {k: [1]}\n", "constants.k", 1, "a number"},
        BadInput{"bouncing_ball:\n  gravity: -10\n", "bouncing_ball", 2, "gravity"},
        BadInput{"plant: 3\n", "plant", 1, "a map of keys"},
        BadInput{"t_end: [1\n", "", 2, "not valid YAML"}));

TEST(ScenarioDocument, OverrideErrorsSayTheyComeFromTheCommandLine) {
  const ScenarioFileError a = ErrorOf("", {{"plant.restitution", 2.0}});
  EXPECT_EQ(a.line(), 0);
  EXPECT_NE(std::string(a.what()).find("(set on the command line)"), std::string::npos) << a.what();
  const ScenarioFileError b = ErrorOf("controllers: [pd]\n", {{"controllers.dissipative.kp", 1.0}});
  EXPECT_NE(std::string(b.what()).find("'dissipative' is an index of the list (0 to 1 - 1) or the name of a law in it (pd)"), std::string::npos) << b.what();
  const ScenarioFileError c = ErrorOf("plant: {force: \"-10\"}\n", {{"plant.force.constant", 1.0}});
  EXPECT_NE(std::string(c.what()).find("'force' is a map"), std::string::npos) << c.what();
  const ScenarioFileError d = ErrorOf("", {{"solver.speed", 1.0}});
  EXPECT_NE(std::string(d.what()).find("a known key"), std::string::npos) << d.what();
}

TEST(ScenarioDocument, MissingFileIsAClearError) {
  try {
    ScenarioDocument::FromFile("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ScenarioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml: cannot be read"), std::string::npos);
  }
}

// An expression that evaluates to NaN mid-run ends the run with model_failure, the time and
// the state, and keeps the arc computed so far.
TEST(ScenarioDocument, ExpressionThatTurnsNanEndsTheRunWithModelFailure) {
  const Scenario s = FromText("plant: {force: \"t < 1 ? -10 : sqrt(-1)\"}\ncontrollers: [pd]\nt_end: 3\n");
  const SimulationResult r = Simulator(s.solver).Simulate(s.MakeProblem(s.controllers.front()));
  EXPECT_EQ(r.status, SimulationStatus::kModelFailure);
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
  ASSERT_FALSE(r.arc.samples.empty());
  EXPECT_GT(r.arc.samples.back().t, 0.9);
  EXPECT_LT(r.end_time, 1.1);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

// The implementation keys: shared under `implementation`, overridden per controller, reachable
// with --set, and each bad value named with its key and line.
TEST(ScenarioDocument, ImplementationKeysReachEveryLawAndCanBeOverridden) {
  const Scenario s = FromText(
      "implementation: {sample_period: 0.01, delay: 0.005, u_max: 12, noise_std: [0.001, 0.002], seed: 9}\n"
      "controllers: [pd, {name: dissipative, sample_period: 0.02, u_max: none}]\n");
  ASSERT_EQ(s.controllers.size(), 2u);
  const ImplementationOptions& pd = s.controllers[0].implementation;
  EXPECT_EQ(pd.sample_period, 0.01);
  EXPECT_EQ(pd.delay, 0.005);
  EXPECT_EQ(pd.u_max, Eigen::VectorXd::Constant(1, 12.0));
  EXPECT_EQ(pd.noise_std, Eigen::Vector2d(0.001, 0.002));
  EXPECT_EQ(pd.seed, 9u);
  const ImplementationOptions& law = s.controllers[1].implementation;
  EXPECT_EQ(law.sample_period, 0.02);
  EXPECT_FALSE(law.saturated());
  EXPECT_EQ(law.delay, 0.005);  // inherited
  const Scenario set = FromText("", {{"implementation.sample_period", 0.05}, {"implementation.noise_std", 0.1}});
  EXPECT_EQ(set.controllers.front().implementation.sample_period, 0.05);
  EXPECT_EQ(set.controllers.front().implementation.noise_std, Eigen::Vector2d(0.1, 0.1));
}

TEST(RejectedInput, ImplementationValuesNameTheirKey) {
  const ScenarioFileError delay = ErrorOf("implementation: {sample_period: 0.01, delay: 0.02}\n");
  EXPECT_NE(std::string(delay.what()).find("implementation.delay = 0.02"), std::string::npos) << delay.what();
  EXPECT_NE(std::string(delay.what()).find("test.yaml:1"), std::string::npos) << delay.what();
  const ScenarioFileError noise = ErrorOf("implementation: {noise_std: 0.1}\n");
  EXPECT_NE(std::string(noise.what()).find("implementation.noise_std"), std::string::npos) << noise.what();
  const ScenarioFileError umax = ErrorOf("controllers: [{name: pd, u_max: -1}]\n");
  EXPECT_NE(std::string(umax.what()).find("controllers[0].u_max = -1"), std::string::npos) << umax.what();
  const ScenarioFileError seed = ErrorOf("implementation: {seed: 1.5}\n");
  EXPECT_NE(std::string(seed.what()).find("implementation.seed"), std::string::npos) << seed.what();
  const ScenarioFileError affine = ErrorOf("solver: {method: affine}\nimplementation: {u_max: 5}\n");
  EXPECT_NE(std::string(affine.what()).find("u_max"), std::string::npos) << affine.what();
}

}  // namespace
}  // namespace hytrack
