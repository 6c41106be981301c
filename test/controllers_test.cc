// The laws of (12): mode selection, and the error dynamics each case produces.

#include <cmath>

#include <gtest/gtest.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/dissipative_tracking_controller.h"
#include "hytrack/controllers/lyapunov.h"
#include "hytrack/controllers/pd_controller.h"

namespace hytrack {
namespace {

using Mode = DissipativeTrackingController::Mode;

ControllerGains PaperGains() { return ControllerGains{}; }  // k_p = 0.2, k_d = 0.4, ε = 1/2

TEST(DissipativeLaw, ModeSelectionOnHandBuiltStates) {
  const DissipativeTrackingController law(PaperGains());
  // Close to each other away from the constraint: first case of (12).
  EXPECT_EQ(law.SelectMode(0, State(1.0, 2.0), State(1.1, 2.05)), Mode::kModeA);
  EXPECT_EQ(law.SelectMode(0, State(1.0, -2.0), State(1.1, -2.05)), Mode::kModeA);
  // r just bounced (r2 > 0), x still falling: x + r/ε is small, V_b < V_a.
  EXPECT_EQ(law.SelectMode(0, State(0.01, 5.0), State(0.01, -10.0)), Mode::kModeB);
  // x just bounced, r still falling (r2 < 0): x/ε + r is small, V_c < V_a.
  EXPECT_EQ(law.SelectMode(0, State(0.01, -10.0), State(0.01, 5.0)), Mode::kModeC);
  // Ties go to the first case: V_a = V_b when r = 0 (and r2 = 0 counts as r2 ≥ 0) ...
  EXPECT_EQ(law.SelectMode(0, State(0.0, 0.0), State(0.3, -0.2)), Mode::kModeA);
  // ... and V_a = V_c when x = 0 with r2 < 0.
  EXPECT_EQ(law.SelectMode(0, State(0.0, -1.0), State(0.0, 0.0)), Mode::kModeA);
  // r2 = 0 exactly uses the r2 ≥ 0 branch: here V_b < V_a would pick b, V_c is not consulted.
  const State r(1.0, 0.0), x(-1.8, 0.2);
  ASSERT_LT(LyapunovB(r, x, PaperGains().P, 0.5), LyapunovA(r, x, PaperGains().P));
  EXPECT_EQ(law.SelectMode(0, r, x), Mode::kModeB);
}

// For each case of (12) the error it regulates obeys ë = −k_p e − k_d ė between impacts:
//   a: e = x − r,   b: e = x + r/ε,   c: e = x + εr,
// with ẍ = f(x) + u and r̈ = f(r) + u_ff. The printed case b leaves (1/ε − 1)(u_ff + f(r)).
TEST(DissipativeLaw, EachCaseGivesLinearErrorDynamics) {
  const ControllerGains g = PaperGains();
  const double eps = g.restitution;
  const DissipativeTrackingController law(g);
  const DissipativeTrackingController printed(g, "printed", ModeBFeedforward::kPrinted);
  const ModelTerms m{-10.0 + 0.3, -10.0 - 0.7, 7.5};  // f(r), f(x), u_ff
  const State r(0.4, 3.0), x(0.7, -2.0);
  const double r_acc = m.f_r + m.u_ff;
  auto x_acc = [&](const TrackingController& c, int mode) {
    return m.f_x + c.Control(0.0, r, x, m, mode);
  };
  auto feedback = [&](const State& e) { return -g.kp * e(0) - g.kd * e(1); };
  EXPECT_NEAR(x_acc(law, Mode::kModeA) - r_acc, feedback(x - r), 1e-12);
  EXPECT_NEAR(x_acc(law, Mode::kModeB) + r_acc / eps, feedback(x + r / eps), 1e-12);
  EXPECT_NEAR(x_acc(law, Mode::kModeC) + eps * r_acc, feedback(x + eps * r), 1e-12);
  EXPECT_NEAR(x_acc(printed, Mode::kModeB) + r_acc / eps - feedback(x + r / eps),
              (1.0 / eps - 1.0) * r_acc, 1e-12);
}

TEST(PdLaw, IsTheFirstCaseEverywhere) {
  const PdController pd(PaperGains());
  const DissipativeTrackingController law(PaperGains());
  const ModelTerms m{-10.0, -10.0, 7.5};
  const State r(0.01, 5.0), x(0.01, -10.0);  // where (12) would use case b
  EXPECT_EQ(pd.NumSwitchingFunctions(), 0);
  EXPECT_DOUBLE_EQ(pd.Control(0, r, x, m, 0), law.Control(0, r, x, m, Mode::kModeA));
}

TEST(Registry, BuiltInLawsAndErrors) {
  const ControllerRegistry& reg = ControllerRegistry::BuiltIn();
  EXPECT_EQ(reg.Names(), (std::vector<std::string>{"pd", "ideal", "dissipative", "dissipative-printed",
                                                "reference-spreading", "hybrid-pd"}));
  // "ideal" is (12) with ε = 1 whatever the gains say (Remark 1): V_b = V_c.
  const auto ideal = reg.Create("ideal", PaperGains());
  EXPECT_EQ(ideal->Restitution(), 1.0);
  EXPECT_EQ(reg.Create("dissipative", PaperGains())->Restitution(), 0.5);
  try {
    reg.Create("mpc", PaperGains());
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
  g.kd = std::nan("");
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("kd"), std::string::npos);
  g = ControllerGains{};
  g.P << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("positive definite"), std::string::npos) << error;
  g.P << 1.0, 0.5, 0.4, 1.0;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("symmetric"), std::string::npos) << error;
  EXPECT_THROW(DissipativeTrackingController{g}, std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
