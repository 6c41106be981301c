#pragma once

// Small controllers and references with closed-form behaviour, for simulator tests.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hytrack/controllers/tracking_controller.h"
#include "hytrack/models/reference_trajectory.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack::testing {

/// `method` at rtol = atol = 1e-12 with an output grid of `output_dt` (0: none): the options of
/// the closed-form tests.
inline SimulatorOptions TightOptions(IntegrationMethod method, double output_dt = 0.0) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  o.output_dt = output_dt;
  return o;
}

/// u = 0: the plant is a free bouncing ball under its force.
class ZeroController final : public TrackingController {
 public:
  std::string Name() const override { return "zero"; }
  double Restitution() const override { return 1.0; }
  bool IsAffine() const override { return true; }
  double Control(double, const State&, const State&, const ModelTerms&, int) const override {
    return 0.0;
  }
};

/// Bang-bang on a switching function: mode 0 (s ≥ 0) applies u0, mode 1 (s < 0) applies u1,
/// with s = x1 − level (on_velocity = false) or s = x2 (on_velocity = true).
class BangBangController final : public TrackingController {
 public:
  BangBangController(double level, double u0, double u1, bool on_velocity = false)
      : level_(level), u0_(u0), u1_(u1), on_velocity_(on_velocity) {}
  std::string Name() const override { return "bang-bang"; }
  double Restitution() const override { return 1.0; }
  bool IsAffine() const override { return true; }  // constant in each mode
  int NumSwitchingFunctions() const override { return 1; }
  void SwitchingFunctions(double, const State&, const State& x, double* s) const override {
    s[0] = on_velocity_ ? x(1) : x(0) - level_;
  }
  int ModeFromSigns(const int* signs) const override { return signs[0] >= 0 ? 0 : 1; }
  double Control(double, const State&, const State&, const ModelTerms&, int mode) const override {
    return mode == 0 ? u0_ : u1_;
  }

 private:
  double level_, u0_, u1_;
  bool on_velocity_;
};

/// A relay on the surface s = (x1 − level) + x2 (+ cubic · (x1 − level)³): mode 0 (s ≥ 0)
/// applies −u_max, mode 1 applies +u_max, and ṡ along any field is given (SwitchingRates), so its
/// sliding motions can be continued. On the surface the plant ẍ = c + u slides with
/// x2 = −(x1 − level) (cubic = 0; a cubic surface is not quadratic in the state, on purpose).
class RelayController final : public TrackingController {
 public:
  RelayController(double level, double u_max, double cubic = 0.0)
      : level_(level), u_max_(u_max), cubic_(cubic) {}
  std::string Name() const override { return "relay"; }
  double Restitution() const override { return 1.0; }
  bool IsAffine() const override { return true; }
  int NumSwitchingFunctions() const override { return 1; }
  void SwitchingFunctions(double, const State&, const State& x, double* s) const override {
    const double e = x(0) - level_;
    s[0] = e + x(1) + cubic_ * e * e * e;
  }
  bool SwitchingRates(double, const State&, const State& x, const State&, const State& x_dot,
                      double* s_dot) const override {
    const double e = x(0) - level_;
    s_dot[0] = x_dot(0) * (1.0 + 3.0 * cubic_ * e * e) + x_dot(1);
    return true;
  }
  int ModeFromSigns(const int* signs) const override { return signs[0] >= 0 ? 0 : 1; }
  double Control(double, const State&, const State&, const ModelTerms&, int mode) const override {
    return mode == 0 ? -u_max_ : u_max_;
  }

 private:
  double level_, u_max_, cubic_;
};

/// A reference that hovers at a fixed state and never impacts (not a solution of (3); used to
/// test the plant copy alone).
class HoverReference final : public ReferenceTrajectory {
 public:
  explicit HoverReference(State r = State(1.0, 0.0)) : r_(r) {}
  State Evaluate(double, int) const override { return r_; }
  double ImpactTime(int) const override { return std::numeric_limits<double>::infinity(); }
  int IntervalAt(double) const override { return 0; }
  std::string Describe() const override { return "hover"; }

 private:
  State r_;
};

}  // namespace hytrack::testing
