// The laws of (12): mode selection, and the error dynamics each case produces.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/lyapunov.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using Mode = DissipativeTrackingLaw::Mode;

ControllerGains PaperGains() { return ControllerGains{}; }  // k_p = 0.2, k_d = 0.4, ε = 1/2

// A law's input on the paper's plant (1) (M = 1, h = −f): r, x, f(t, x) and r̈ = f(t, r) + u_ff.
struct PlantInput {
  PlantInput(const State& r, const State& x, double f_x = -10.0, double r_acc = -2.5)
      : r_q(testing::Vec1(r(0))), r_v(testing::Vec1(r(1))), r_a(testing::Vec1(r_acc)), q(testing::Vec1(x(0))),
        v(testing::Vec1(x(1))), M(Eigen::MatrixXd::Identity(1, 1)), h(testing::Vec1(-f_x)),
        plant(testing::GravityPlant(0.5)), in(0.0, r_q, r_v, r_a, q, v, M, h, *plant, history) {}
  Eigen::VectorXd r_q, r_v, r_a, q, v;
  Eigen::MatrixXd M;
  Eigen::VectorXd h;
  std::shared_ptr<const OneDofPlant> plant;
  ImpactHistory history;
  LawInput in;
};

DissipativeTrackingLaw Twelve(const ControllerGains& g, ModeBFeedforward mode_b = ModeBFeedforward::kCorrected) {
  return DissipativeTrackingLaw(g, ImpactLinearization::At(*testing::GravityPlant(0.5), testing::Vec1(0.0)),
                                "dissipative", mode_b);
}

double U(const TrackingLaw& law, const PlantInput& p, int mode) {
  Eigen::VectorXd u(1);
  law.Control(p.in, mode, u);
  return u(0);
}

TEST(DissipativeLaw, ModeSelectionOnHandBuiltStates) {
  const DissipativeTrackingLaw law = Twelve(PaperGains());
  auto mode = [&](const State& r, const State& x) { return law.SelectMode(PlantInput(r, x).in); };
  // Close to each other away from the constraint: first case of (12).
  EXPECT_EQ(mode(State(1.0, 2.0), State(1.1, 2.05)), Mode::kModeA);
  EXPECT_EQ(mode(State(1.0, -2.0), State(1.1, -2.05)), Mode::kModeA);
  // r just bounced (r2 > 0), x still falling: x + r/ε is small, V_b < V_a.
  EXPECT_EQ(mode(State(0.01, 5.0), State(0.01, -10.0)), Mode::kModeB);
  // x just bounced, r still falling (r2 < 0): x/ε + r is small, V_c < V_a.
  EXPECT_EQ(mode(State(0.01, -10.0), State(0.01, 5.0)), Mode::kModeC);
  // Ties go to the first case: V_a = V_b when r = 0 (and r2 = 0 counts as r2 ≥ 0) ...
  EXPECT_EQ(mode(State(0.0, 0.0), State(0.3, -0.2)), Mode::kModeA);
  // ... and V_a = V_c when x = 0 with r2 < 0.
  EXPECT_EQ(mode(State(0.0, -1.0), State(0.0, 0.0)), Mode::kModeA);
  // r2 = 0 exactly uses the r2 ≥ 0 branch: here V_b < V_a would pick b, V_c is not consulted.
  const State r(1.0, 0.0), x(-1.8, 0.2);
  ASSERT_LT(LyapunovB(r, x, PaperGains().P, 0.5), LyapunovA(r, x, PaperGains().P));
  EXPECT_EQ(mode(r, x), Mode::kModeB);
}

// V_a, V_b, V_c of the law are (11): |x − r|²_P, |x + r/ε|²_P, |x/ε + r|²_P.
TEST(DissipativeLaw, LyapunovFunctionsAreThoseOf11) {
  const DissipativeTrackingLaw law = Twelve(PaperGains());
  const State r(0.4, 3.0), x(0.7, -2.0);
  const PlantInput p(r, x);
  const Eigen::Vector3d v = law.LyapunovFunctions(p.r_q, p.r_v, p.q, p.v);
  const Eigen::Matrix2d P = PaperGains().P;
  EXPECT_NEAR(v(0), LyapunovA(r, x, P), 1e-13);
  EXPECT_NEAR(v(1), LyapunovB(r, x, P, 0.5), 1e-13);
  EXPECT_NEAR(v(2), LyapunovC(r, x, P, 0.5), 1e-13);
}

// For each case of (12) the error it regulates obeys ë = −k_p e − k_d ė between impacts:
//   a: e = x − r,   b: e = x + r/ε,   c: e = x + εr,
// with ẍ = f(x) + u and r̈ = f(r) + u_ff. The printed case b leaves (1/ε − 1)(u_ff + f(r)).
TEST(DissipativeLaw, EachCaseGivesLinearErrorDynamics) {
  const ControllerGains g = PaperGains();
  const double eps = g.restitution, kp = g.kp(0, 0), kd = g.kd(0, 0);
  const DissipativeTrackingLaw law = Twelve(g);
  const DissipativeTrackingLaw printed = Twelve(g, ModeBFeedforward::kPrinted);
  const double f_r = -10.0 + 0.3, f_x = -10.0 - 0.7, u_ff = 7.5;
  const State r(0.4, 3.0), x(0.7, -2.0);
  const double r_acc = f_r + u_ff;
  const PlantInput p(r, x, f_x, r_acc);
  auto x_acc = [&](const TrackingLaw& c, int mode) { return f_x + U(c, p, mode); };
  auto feedback = [&](const State& e) { return -kp * e(0) - kd * e(1); };
  EXPECT_NEAR(x_acc(law, Mode::kModeA) - r_acc, feedback(x - r), 1e-12);
  EXPECT_NEAR(x_acc(law, Mode::kModeB) + r_acc / eps, feedback(x + r / eps), 1e-12);
  EXPECT_NEAR(x_acc(law, Mode::kModeC) + eps * r_acc, feedback(x + eps * r), 1e-12);
  EXPECT_NEAR(x_acc(printed, Mode::kModeB) + r_acc / eps - feedback(x + r / eps), (1.0 / eps - 1.0) * r_acc, 1e-12);
}

TEST(PdLaw, IsTheFirstCaseEverywhere) {
  const ComputedTorquePd pd(PaperGains());
  const DissipativeTrackingLaw law = Twelve(PaperGains());
  const PlantInput p(State(0.01, 5.0), State(0.01, -10.0));  // where (12) would use case b
  EXPECT_EQ(pd.NumSwitchingFunctions(), 0);
  EXPECT_DOUBLE_EQ(U(pd, p, 0), U(law, p, Mode::kModeA));
}

TEST(Registry, BuiltInLawsAndErrors) {
  const ControllerRegistry& reg = ControllerRegistry::BuiltIn();
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"pd", "ideal", "dissipative", "dissipative-printed",
                                                   "reference-spreading", "hybrid-pd"}));
  const LawSetup setup = LawSetup::OneDof(testing::GravityPlant(0.5), PaperGains());
  // "ideal" is (12) with ε = 1 whatever the gains say (Remark 1): V_b = V_c.
  const auto ideal = reg.Create("ideal", setup);
  EXPECT_EQ(ideal->Restitution(), 1.0);
  EXPECT_EQ(reg.Create("dissipative", setup)->Restitution(), 0.5);
  try {
    reg.Create("mpc", setup);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'mpc'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("dissipative"), std::string::npos);
  }
}

TEST(ControllerGains, ValidationNamesFieldValueAndRule) {
  std::string error;
  ControllerGains g;
  g.restitution = 1.5;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("ControllerGains::restitution = 1.5"), std::string::npos) << error;
  g = ControllerGains{};
  g.kd(0, 0) = std::nan("");
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("kd"), std::string::npos);
  g = ControllerGains{};
  g.P << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("positive definite"), std::string::npos) << error;
  g.P << 1.0, 0.5, 0.4, 1.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("symmetric"), std::string::npos) << error;
  EXPECT_THROW(Twelve(g), std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
