// The sampled-data implementation (ImplementationOptions) against closed forms: the zero-order
// hold with and without delay against the exact discrete-time solution, saturation against a
// constant-input flight, h → 0 against the continuous law, and reproducible noise.

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

const IntegrationMethod kBoth[] = {IntegrationMethod::kAdams, IntegrationMethod::kAffine};

SimulatorOptions Options(IntegrationMethod method, double output_dt = 0.0) {
  return testing::TightOptions(method, output_dt);
}

// ẍ = u (no force) under PD, u = −k_p (x1 − 5) − k_d x2, against an integrated reference at rest
// at r = (5, 0) (f = 0, u_ff = 0, so ṙ = 0), from x(0) = (6, 0): no impacts.
HybridProblem DoubleIntegrator(double kp, double kd, const ImplementationOptions& implementation,
                               double t_end) {
  const auto none = std::make_shared<StandardForce>(StandardForceParameters{});
  HybridProblem p;
  p.model = std::make_shared<OneDofPlant>(none, 0.5);
  p.reference = std::make_shared<OneDofReference>(nullptr, nullptr, none);
  p.law = std::make_shared<ComputedTorquePd>(ControllerGains::OneDof(kp, kd, ControllerGains::PaperP(), 0.5));
  testing::SetR0(&p, State(5.0, 0.0));
  testing::SetX0(&p, State(6.0, 0.0));
  p.t_end = t_end;
  p.implementation = implementation;
  return p;
}

// The exact discrete-time solution of the double integrator under a zero-order hold with delay
// d ∈ [0, h]: u_k = −K e_k is applied on [t_k + d, t_{k+1} + d), u = 0 before t_0 + d, so
//   e_{k+1} = Φ e_k + Γ₁ u_{k−1} + Γ₀ u_k,  Φ = [[1, h], [0, 1]],
//   Γ₀ = [(h − d)²/2, h − d] (u_k over the last h − d), Γ₁ = [d²/2 + (h − d) d, d] (u_{k−1} over
//   the first d, then carried by Φ over h − d).
TEST(SampledData, ZeroOrderHoldMatchesTheExactDiscreteSolution) {
  const double kp = 2.0, kd = 1.0, h = 0.1;
  for (double d : {0.0, 0.05, 0.1}) {
    std::vector<State> exact;
    State e(1.0, 0.0);
    double u_previous = 0.0;
    for (int k = 0; k <= 60; ++k) {
      exact.push_back(e);
      const double u = -kp * e(0) - kd * e(1);
      const double a = h - d;
      e = State(e(0) + h * e(1) + 0.5 * a * a * u + (0.5 * d * d + a * d) * u_previous,
                e(1) + a * u + d * u_previous);
      u_previous = u;
    }
    for (IntegrationMethod method : kBoth) {
      ImplementationOptions im;
      im.sample_period = h;
      im.delay = d;
      const SimulationResult res =
          Simulator(Options(method, h)).Simulate(DoubleIntegrator(kp, kd, im, 6.0));
      ASSERT_TRUE(res.ReachedEnd()) << ToString(method) << ": " << res.message;
      // Adams restarts at every update (60 of them at rtol = 1e-12); the affine flow is exact.
      const double tolerance = method == IntegrationMethod::kAffine ? 1e-12 : 1e-9;
      int checked = 0;
      for (const ArcSample& s : res.arc.samples) {
        if (s.kind != SampleKind::kGrid) continue;
        const int k = static_cast<int>(std::lround(s.t / h));
        ASSERT_LT(k, static_cast<int>(exact.size()));
        EXPECT_NEAR(s.q(0) - 5.0, exact[k](0), tolerance) << ToString(method) << " d = " << d << " k = " << k;
        EXPECT_NEAR(s.v(0), exact[k](1), tolerance) << ToString(method) << " d = " << d << " k = " << k;
        ++checked;
      }
      EXPECT_GE(checked, 60) << ToString(method);  // t = 6 itself may be the end row
    }
  }
}

// Saturation: k_p = 100 (k_d = 1e-6, negligible) asks for u = −100 at x1 − 5 = 1, |u| ≤ 1 holds
// it at −1, so the plant flies under constant input, x1 = 6 − t²/2, x2 = −t, until
// |u| = 100 |x1 − 5| ≤ 1, i.e. up to t = √(2·0.99) = 1.407. The run ends at 1.35, inside that
// flight: saturated all the time, and the largest request is the first, 100. Continuous (Adams)
// and sampled at h = 0.01 (both integrators).
TEST(Saturation, SaturatedFlightIsTheConstantInputFlight) {
  const double t_free = std::sqrt(2.0 * 0.99);
  for (double h : {0.0, 0.01}) {
    for (IntegrationMethod method : kBoth) {
      ImplementationOptions im;
      im.sample_period = h;
      im.u_max = testing::Vec1(1.0);
      const HybridProblem p = DoubleIntegrator(100.0, 1e-6, im, 1.35);  // k_d > 0 is required
      if (h == 0.0 && method == IntegrationMethod::kAffine) {
        // A saturated continuous law is not affine: refused before the run, naming u_max.
        try {
          Simulator(Options(method, 0.01)).Simulate(p);
          ADD_FAILURE() << "affine accepted a saturated continuous law";
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("u_max"), std::string::npos) << e.what();
        }
        continue;
      }
      const SimulationResult res = Simulator(Options(method, 0.01)).Simulate(p);
      ASSERT_TRUE(res.ReachedEnd()) << ToString(method) << ": " << res.message;
      for (const ArcSample& s : res.arc.samples) {
        if (s.kind != SampleKind::kGrid) continue;
        EXPECT_NEAR(s.q(0), 6.0 - 0.5 * s.t * s.t, 1e-9) << "h = " << h << " t = " << s.t;
        EXPECT_NEAR(s.v(0), -s.t, 1e-9) << "h = " << h << " t = " << s.t;
        EXPECT_DOUBLE_EQ(s.u(0), -1.0) << "h = " << h << " t = " << s.t;
      }
      EXPECT_NEAR(res.u_requested_max, 100.0, 1e-6) << "h = " << h;
      EXPECT_DOUBLE_EQ(res.saturated_fraction, 1.0) << "h = " << h << " " << ToString(method);
      EXPECT_LT(res.end_time, t_free);
    }
  }
}

// h → 0: law (12) on the paper's example, sampled, approaches the continuous run; the first
// plant impact time converges (the hold's error is O(h)).
TEST(SampledData, ShortSamplePeriodsApproachTheContinuousLaw) {
  const Scenario scenario = Scenario::Paper();
  auto first_impact = [&](double h) {
    ControllerSpec spec = scenario.SpecFor("dissipative");
    spec.implementation.sample_period = h;
    const SimulationResult res =
        Simulator(Options(IntegrationMethod::kAffine, 0.0)).Simulate(scenario.MakeProblem(spec));
    EXPECT_TRUE(res.ReachedEnd()) << res.message;
    return res.arc.PlantImpactTimes().front();
  };
  const double continuous = first_impact(0.0);
  double previous = 1.0;
  for (double h : {1e-2, 1e-3, 1e-4}) {
    const double error = std::abs(first_impact(h) - continuous);
    EXPECT_LT(error, previous / 5.0) << "h = " << h;
    previous = error;
  }
  EXPECT_LT(previous, 1e-4);
}

// Noise: the same seed gives the same run, another seed another one; validation of the keys.
TEST(Noise, SeededNoiseIsReproducible) {
  Scenario scenario = Scenario::Paper();
  auto run = [&](std::uint64_t seed) {
    ControllerSpec spec = scenario.SpecFor("dissipative");
    spec.implementation.sample_period = 0.01;
    spec.implementation.noise_std = Eigen::Vector2d(0.01, 0.01);
    spec.implementation.seed = seed;
    return Simulator(Options(IntegrationMethod::kAffine, 0.0)).Simulate(scenario.MakeProblem(spec));
  };
  const SimulationResult a = run(1), b = run(1), c = run(2);
  ASSERT_TRUE(a.ReachedEnd()) << a.message;
  EXPECT_EQ(a.arc.PlantImpactTimes(), b.arc.PlantImpactTimes());
  EXPECT_EQ(testing::X(a.arc.samples.back()), testing::X(b.arc.samples.back()));
  EXPECT_NE(testing::X(a.arc.samples.back()), testing::X(c.arc.samples.back()));
  EXPECT_NE(PointSeed(7, 0), PointSeed(7, 1));
}

TEST(ImplementationOptions, RulesNameTheField) {
  std::string error;
  ImplementationOptions o;
  o.delay = 0.1;
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  EXPECT_NE(error.find("ImplementationOptions::delay = 0.1"), std::string::npos) << error;
  o = ImplementationOptions();
  o.sample_period = 0.1;
  o.delay = 0.2;
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  o = ImplementationOptions();
  o.noise_std = Eigen::Vector2d(0.1, 0.0);
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  EXPECT_NE(error.find("noise only with sample_period > 0"), std::string::npos) << error;
  o = ImplementationOptions();
  o.u_max = testing::Vec1(0.0);
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  EXPECT_NE(error.find("u_max"), std::string::npos) << error;
  o = ImplementationOptions();
  o.sample_period = -1.0;
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  o = ImplementationOptions();
  o.u_max = testing::Vec2(1.0, 2.0);  // two bounds for one input
  EXPECT_FALSE(o.IsValid(1, 1, &error));
  EXPECT_NE(error.find("u_max"), std::string::npos) << error;
}

}  // namespace
}  // namespace hytrack
