#pragma once

// A hysteresis variant of law (12): it enters case b when V_b < (1 − η) V_a and leaves it only
// when V_a < (1 − η) V_b (likewise for c), so a plant near V_a = V_b no longer switches back and
// forth. The control in each case is (12)'s; η = 0 switches where (12) does. It runs on any
// model law (12) runs on (the 1-DOF plant, a linear model, an arm).

#include <string>

#include <hytrack/controllers/controller_registry.h>
#include <hytrack/controllers/dissipative_tracking_law.h>
#include <hytrack/controllers/impact_linearization.h>

class HysteresisLaw final : public hytrack::TrackingLaw {
 public:
  using Law = hytrack::DissipativeTrackingLaw;

  /// Law (12) with the setup's gains, linearised at its impact configuration.
  HysteresisLaw(const hytrack::LawSetup& setup, double eta)
      : law_(setup.gains, hytrack::ImpactLinearization::At(*setup.model, setup.q_impact)), keep_(1.0 - eta) {}

  std::string Name() const override { return "hysteresis"; }
  double Restitution() const override { return law_.Restitution(); }
  bool IsAffine() const override { return true; }  // (12)'s control in every case
  int NumSwitchingFunctions() const override { return 5; }

  // s_0 = γ_r (r2 for the paper's plant) picks the pair (a, b) or (a, c); s_1, s_3 enter b, c;
  // s_2, s_4 leave them.
  void SwitchingFunctions(const hytrack::LawInput& in, double* s) const override {
    const Eigen::Vector3d v = law_.LyapunovFunctions(in.r_q, in.r_v, in.q, in.v);
    s[0] = law_.impact().w_star.dot(in.r_v);
    s[1] = v(1) - keep_ * v(0);
    s[2] = v(0) - keep_ * v(1);
    s[3] = v(2) - keep_ * v(0);
    s[4] = v(0) - keep_ * v(2);
  }

  // The memory: which threshold applies depends on the current case.
  int NextMode(const int* s, int current) const override {
    if (s[0] >= 0) {
      if (current == Law::kModeB) return s[2] < 0 ? Law::kModeA : Law::kModeB;
      return s[1] < 0 ? Law::kModeB : Law::kModeA;
    }
    if (current == Law::kModeC) return s[4] < 0 ? Law::kModeA : Law::kModeC;
    return s[3] < 0 ? Law::kModeC : Law::kModeA;
  }
  int ModeFromSigns(const int* s) const override { return NextMode(s, Law::kModeA); }

  void Control(const hytrack::LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override {
    law_.Control(in, mode, u);
  }
  double Lyapunov(const hytrack::LawInput& in, int mode) const override { return law_.Lyapunov(in, mode); }

 private:
  Law law_;
  double keep_;  // 1 − η
};
