#pragma once

#include <string>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_controller.h"

namespace hytrack {

/// Which feedforward term the second case of (12) uses.
enum class ModeBFeedforward {
  /// −(1/ε)(u_ff + f(t, r)): makes e_b = x + r/ε obey ë_b = −k_p e_b − k_d ė_b, as Theorem 2
  /// needs (default; see the README, "Deviations from the printed paper").
  kCorrected,
  /// −(u_ff + f(t, r)) as printed in (12); leaves the residual (1/ε − 1)(u_ff + f(t, r)) in
  /// ë_b, which violates (10d) for ε < 1. Kept for reproducing the printed text.
  kPrinted,
};

/// The switching tracking law (12) with the Lyapunov functions (11):
///   mode a (V_a ≤ V_b, r2 ≥ 0  or  V_a ≤ V_c, r2 < 0):
///     u = −f(t,x) + (u_ff + f(t,r)) − K(x − r)
///   mode b (V_b < V_a, r2 ≥ 0; the reference has jumped, the plant not yet):
///     u = −f(t,x) − (1/ε)(u_ff + f(t,r)) − K(x + r/ε)        [printed: −(u_ff + f(t,r))]
///   mode c (V_c < V_a, r2 < 0; the plant has jumped, the reference not yet):
///     u = −f(t,x) − ε(u_ff + f(t,r)) − K(x + εr)
/// with K = [k_p k_d] and ε the law's own restitution coefficient. With ε = 1 this is the law of
/// [11] (Remark 1), registered as "ideal".
///
/// Switching functions: s_0 = r2, s_1 = V_b − V_a, s_2 = V_c − V_a.
class DissipativeTrackingController final : public TrackingController {
 public:
  enum Mode { kModeA = 0, kModeB = 1, kModeC = 2 };

  /// @throws std::invalid_argument when `gains` is not valid.
  DissipativeTrackingController(const ControllerGains& gains, std::string name = "dissipative",
                                ModeBFeedforward mode_b = ModeBFeedforward::kCorrected);

  std::string Name() const override { return name_; }
  double Restitution() const override { return gains_.restitution; }
  int NumSwitchingFunctions() const override { return 3; }
  bool RequiresTheoremTwo() const override { return true; }
  bool IsAffine() const override { return true; }
  void SwitchingFunctions(double t, const State& r, const State& x, double* s) const override;
  /// ṙ2, V̇_b − V̇_a, V̇_c − V̇_a along (ṙ, ẋ), from (11): V̇_a = 2(x − r)ᵀP(ẋ − ṙ),
  /// V̇_b = 2(x + r/ε)ᵀP(ẋ + ṙ/ε), V̇_c = 2(x/ε + r)ᵀP(ẋ/ε + ṙ).
  bool SwitchingRates(double t, const State& r, const State& x, const State& r_dot,
                      const State& x_dot, double* s_dot) const override;
  int ModeFromSigns(const int* signs) const override;
  bool Watches(int i, const int* signs) const override;
  /// Law (12) in mode `mode` (0: case a, 1: case b, 2: case c) [m/s^2].
  double Control(double t, const State& r, const State& x, const ModelTerms& terms,
                 int mode) const override;

  const ControllerGains& gains() const { return gains_; }
  ModeBFeedforward mode_b_feedforward() const { return mode_b_; }

 private:
  double Feedback(const Eigen::Vector2d& e) const { return gains_.kp * e(0) + gains_.kd * e(1); }

  ControllerGains gains_;
  std::string name_;
  ModeBFeedforward mode_b_;
};

}  // namespace hytrack
