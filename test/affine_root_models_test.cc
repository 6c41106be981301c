// The affine method's certified signs at the integrator level (issue 24, item 5): root functions
// whose models are reused across restarts, held constant while their slot is unused and used
// again, or replaced by another function, and quadratic models on long series (the truncated
// Cauchy product). Every crossing is found at its closed-form time to rounding.

#include <cmath>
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

}  // namespace
}  // namespace hytrack
