#pragma once

// A hysteresis variant of law (12): it enters case b when V_b < (1 − η) V_a and leaves it only
// when V_a < (1 − η) V_b (likewise for c), so a plant near V_a = V_b no longer switches back and
// forth. The control in each case is (12)'s; η = 0 switches where (12) does.

#include <string>

#include <hytrack/controllers/dissipative_tracking_controller.h>
#include <hytrack/controllers/lyapunov.h>

class HysteresisLaw final : public hytrack::TrackingController {
 public:
  using Law = hytrack::DissipativeTrackingController;

  HysteresisLaw(const hytrack::ControllerGains& gains, double eta) : law_(gains), keep_(1.0 - eta) {}

  std::string Name() const override { return "hysteresis"; }
  double Restitution() const override { return law_.Restitution(); }
  bool IsAffine() const override { return true; }  // (12)'s control in every case
  int NumSwitchingFunctions() const override { return 5; }

  // s_0 = r2 picks the pair (a, b) or (a, c); s_1, s_3 enter b, c; s_2, s_4 leave them.
  void SwitchingFunctions(double, const hytrack::State& r, const hytrack::State& x,
                          double* s) const override {
    const hytrack::ControllerGains& g = law_.gains();
    const double va = hytrack::LyapunovA(r, x, g.P);
    const double vb = hytrack::LyapunovB(r, x, g.P, g.restitution);
    const double vc = hytrack::LyapunovC(r, x, g.P, g.restitution);
    s[0] = r(1);
    s[1] = vb - keep_ * va;
    s[2] = va - keep_ * vb;
    s[3] = vc - keep_ * va;
    s[4] = va - keep_ * vc;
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

  double Control(double t, const hytrack::State& r, const hytrack::State& x,
                 const hytrack::ModelTerms& terms, int mode) const override {
    return law_.Control(t, r, x, terms, mode);
  }

 private:
  Law law_;
  double keep_;  // 1 − η
};
