// The affine method's certified signs at the integrator level: root functions
// whose models are reused across restarts, held constant while their slot is unused and used
// again, or replaced by another function, and quadratic models on long series (the truncated
// Cauchy product). Every crossing is found at its closed-form time to rounding.

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ẏ = (1, y0, y3, −y2): y0 = t, y1 = t²/2 from y(0) = (0, 0, 0, 1), (y2, y3) = (sin t, cos t).
// One root function, whose meaning is set per segment as an event set masks a slot.
struct Switchable {
  enum Phase { kFar, kHeld, kNear, kQuadratic, kParabola } phase = kFar;
  static int Rhs(double /*t*/, const double* y, double* dy, void* /*data*/) {
    dy[0] = 1.0;
    dy[1] = y[0];
    dy[2] = y[3];
    dy[3] = -y[2];
    return 0;
  }
  static int Roots(double /*t*/, const double* y, double* g, void* data) {
    switch (static_cast<Switchable*>(data)->phase) {
      case kFar: g[0] = 4.5 - y[0]; break;                // t = 4.5
      case kHeld: g[0] = 1.0; break;                      // an unused slot
      case kNear: g[0] = y[0] - 2.5; break;               // t = 2.5: same gradient, other function
      case kQuadratic: g[0] = y[2] * y[3] - 0.25; break;  // sin 2t = 1/2
      case kParabola: g[0] = 12.5 - y[1]; break;          // t²/2 = 12.5: t = 5
    }
    return 0;
  }
};

// Steps from `t` (state y) to the first root or `stop`; the time reached.
double RunSegment(BasicAffineFlowIntegrator<4>* integrator, double* t, double* y, double stop, bool* root) {
  integrator->Restart(*t, y, stop);
  for (int steps = 0; steps < 10000; ++steps) {
    const int flag = integrator->Step(t, y);
    EXPECT_GE(flag, 0) << integrator->LastError();
    if (flag == kStepRoot || flag == kStepStop || flag < 0) {
      *root = flag == kStepRoot;
      return *t;
    }
  }
  ADD_FAILURE() << "no end of segment";
  return *t;
}

TEST(AffineRootModels, ASlotsFunctionMayBeHeldReplacedAndUsedAgainAcrossRestarts) {
  Switchable data;
  SegmentSystem system;
  system.size = 4;
  system.rhs = &Switchable::Rhs;
  system.roots = &Switchable::Roots;
  system.data = &data;
  system.root_directions = {0};
  SimulatorOptions options;
  options.method = IntegrationMethod::kAffine;
  BasicAffineFlowIntegrator<4> integrator(system, options);
  double t = 0.0, y[4] = {0.0, 0.0, 0.0, 1.0};
  bool root = false;
  // Each segment: its phase, its stop time, and the root expected in it (or none: −1).
  struct Segment {
    Switchable::Phase phase;
    double stop, root;
  };
  // kFar comes back after kHeld twice: first after kNear took its slot (a new fit), then
  // straight after being held (its kept model).
  const Segment segments[] = {
      {Switchable::kNear, 3.0, 2.5},   {Switchable::kHeld, 3.0, -1.0},       {Switchable::kFar, 3.5, -1.0},
      {Switchable::kHeld, 4.0, -1.0},  {Switchable::kFar, 10.0, 4.5},        {Switchable::kParabola, 10.0, 5.0},
      {Switchable::kQuadratic, 10.0, kPi / 12.0 + 2.0 * kPi},  // sin 2t = 1/2: the first root after t = 5
  };
  for (const Segment& s : segments) {
    data.phase = s.phase;
    const double end = RunSegment(&integrator, &t, y, s.stop, &root);
    if (s.root < 0.0) {
      EXPECT_FALSE(root) << "phase " << s.phase << " crossed at " << end;
      EXPECT_EQ(end, s.stop);
    } else {
      ASSERT_TRUE(root) << "phase " << s.phase << " reached " << end;
      EXPECT_NEAR(end, s.root, 4e-15 * std::max(1.0, s.root)) << "phase " << s.phase;
    }
    // The flow is exact: the state is the closed form at the segment's end.
    EXPECT_NEAR(y[0], t, 1e-14);
    EXPECT_NEAR(y[1], 0.5 * t * t, 1e-13);
    EXPECT_NEAR(y[2], std::sin(t), 1e-13);
    EXPECT_NEAR(y[3], std::cos(t), 1e-13);
    t = end;
  }
  // sin 2t = 1/2 at 2t = π/6 + 2kπ and 5π/6 + 2kπ: the next root, from a restart at this one.
  const double next = RunSegment(&integrator, &t, y, 12.0, &root);
  ASSERT_TRUE(root);
  EXPECT_NEAR(next, 5.0 * kPi / 12.0 + 2.0 * kPi, 1e-14);
}

// ẏ = (1, c, 0, 0): y0 = t, y1 = ∫c from y(0) = 0, with c set per segment; g = y1 − target.
// Along the flow y0 = t and y2 = y3 = 0, so an evaluation of g off that is one of the
// integrator's probes (a fit's or a reused model's check; all but the fit's ±e_1 are seen).
struct Ramp {
  double c = 1.0, target = 1.0;
  long probes = 0;
  static int Rhs(double /*t*/, const double* /*y*/, double* dy, void* data) {
    dy[0] = 1.0;
    dy[1] = static_cast<Ramp*>(data)->c;
    dy[2] = dy[3] = 0.0;
    return 0;
  }
  static int Roots(double t, const double* y, double* g, void* data) {
    Ramp* ramp = static_cast<Ramp*>(data);
    if (std::abs(y[0] - t) > 1e-9 || y[2] != 0.0 || y[3] != 0.0) ++ramp->probes;
    g[0] = y[1] - ramp->target;
    return 0;
  }
};

SegmentSystem RampSystem(Ramp* data) {
  SegmentSystem system;
  system.size = 4;
  system.rhs = &Ramp::Rhs;
  system.roots = &Ramp::Roots;
  system.data = data;
  system.root_directions = {0};
  return system;
}

SimulatorOptions AffineOptions() {
  SimulatorOptions options;
  options.method = IntegrationMethod::kAffine;
  return options;
}

// A root a few ulp after the stop time is the stop's event time: with the window the step that
// ends at the stop reports it, at its own time past the stop; beyond the window, or without one,
// the segment ends at the stop and the root is the next segment's.
TEST(AffineRootModels, ARootWithinTheStopWindowIsReportedAtTheStop) {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const double stop = 3.0, window = 64.0 * kEps * stop;
  for (const double after : {8.0 * kEps * stop, 0.5 * window, 2.0 * window}) {
    for (const bool with_window : {true, false}) {
      Ramp data;
      data.target = stop + after;  // y1 = t crosses at stop + after
      BasicAffineFlowIntegrator<4> integrator(RampSystem(&data), AffineOptions());
      double t = 0.0, y[4] = {0.0, 0.0, 0.0, 0.0};
      integrator.Restart(t, y, stop);
      if (with_window) integrator.SetStopWindow(window);
      int flag = kStepTaken;
      while (flag == kStepTaken) flag = integrator.Step(&t, y);
      if (with_window && after <= window) {
        ASSERT_EQ(flag, kStepRoot) << "after " << after;
        int found = 0;
        integrator.RootsFound(&found);
        EXPECT_EQ(found, 1);
        EXPECT_GT(t, stop);
        EXPECT_NEAR(t, data.target, 4.0 * kEps * stop);
        EXPECT_GE(y[1], data.target);  // crossed
        EXPECT_NEAR(y[1], data.target, 8.0 * kEps * stop);
      } else {
        EXPECT_EQ(t, stop) << "after " << after;
        ASSERT_EQ(flag, kStepStop) << "after " << after << (with_window ? " with" : " without");
        EXPECT_NEAR(y[1], stop, 4.0 * kEps * stop);
        integrator.Restart(t, y, 10.0);  // a new segment finds the root
        flag = kStepTaken;
        while (flag == kStepTaken) flag = integrator.Step(&t, y);
        ASSERT_EQ(flag, kStepRoot);
        EXPECT_NEAR(t, data.target, 4.0 * kEps * stop);
      }
    }
  }
}

// A restart with a key seen before takes A, b and the root models from that restart: one
// evaluation of F (the check) instead of n + 3, and no probe of g (a fit takes 15, a reuse of
// the previous segment's models 1). A key that lies about F (c changed under the same key) fails
// the check and is linearised anew, so the flow stays exact.
TEST(AffineRootModels, ASegmentKeyReusesTheFieldAndAWrongKeyFallsBackToLinearize) {
  Ramp data;
  data.target = 10.0;
  BasicAffineFlowIntegrator<4> integrator(RampSystem(&data), AffineOptions());
  const std::vector<double> key = {1.0, 0.0};
  double t = 0.0, y[4] = {0.0, 0.0, 0.0, 0.0};
  auto evals = [&]() {
    SimulationStatistics stats;
    integrator.AddStatistics(&stats);
    return std::pair<long, long>(stats.rhs_evals, data.probes);
  };
  auto segment = [&](double c, double stop, bool keyed) {
    data.c = c;
    if (keyed) integrator.SetSegmentKey(key);
    const auto before = evals();
    integrator.Restart(t, y, stop);
    int flag = kStepTaken;
    while (flag == kStepTaken) flag = integrator.Step(&t, y);
    const auto after = evals();
    return std::make_tuple(flag, after.first - before.first, after.second - before.second);
  };
  // The first keyed segment linearises (n + 3 = 7 evaluations of F) and fits g (1 + 2n +
  // n(n − 1)/2 = 15 probes; the counter misses the two that move only y1, y0 ± s_1 e_1: 13).
  EXPECT_EQ(segment(1.0, 1.0, true), std::make_tuple(int{kStepStop}, 7L, 13L));
  // The same key again: one evaluation of F and no probe.
  EXPECT_EQ(segment(1.0, 2.0, true), std::make_tuple(int{kStepStop}, 1L, 0L));
  EXPECT_NEAR(y[1], 2.0, 1e-15);
  // The key lies: c = 3 now. F at the start is not A y + b, so Linearize runs again (1 + 7);
  // g is the same function, so its models hold. y1 = 2 + 3 (t − 2) = 10 at t = 14/3.
  EXPECT_EQ(segment(3.0, 6.0, true), std::make_tuple(int{kStepRoot}, 8L, 0L));
  EXPECT_NEAR(t, 14.0 / 3.0, 1e-14);
  // Without a key nothing comes from the memo: Linearize, and the previous models checked at
  // one probe.
  EXPECT_EQ(segment(3.0, 6.0, false), std::make_tuple(int{kStepStop}, 7L, 1L));
  EXPECT_NEAR(y[1], 10.0 + 3.0 * (6.0 - 14.0 / 3.0), 1e-13);
}

}  // namespace
}  // namespace hytrack
