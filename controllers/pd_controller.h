#pragma once

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_controller.h"

namespace hytrack {

/// The Euclidean PD baseline: feedback linearisation plus PD on e = x − r,
///   u = −f(t, x) + u_ff(t) + f(t, r) − [k_p k_d](x − r),
/// which is the first case of (12) used everywhere, with no switching. Between impacts it gives
/// ë = −k_p e − k_d ė; it ignores the impact-time mismatch.
class PdController final : public TrackingController {
 public:
  /// @throws std::invalid_argument when `gains` is not valid.
  explicit PdController(const ControllerGains& gains);

  std::string Name() const override { return "pd"; }
  double Restitution() const override { return gains_.restitution; }
  /// u = u_ff + f(t, r) − f(t, x) − k_p (x1 − r1) − k_d (x2 − r2) [m/s^2].
  bool IsAffine() const override { return true; }
  double Control(double t, const State& r, const State& x, const ModelTerms& terms,
                 int mode) const override;

  const ControllerGains& gains() const { return gains_; }

 private:
  ControllerGains gains_;
};

}  // namespace hytrack
