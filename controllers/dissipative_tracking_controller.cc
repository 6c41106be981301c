#include "hytrack/controllers/dissipative_tracking_controller.h"

#include <utility>

#include "hytrack/controllers/lyapunov.h"
#include "hytrack/models/validation.h"

namespace hytrack {

DissipativeTrackingController::DissipativeTrackingController(const ControllerGains& gains,
                                                             std::string name,
                                                             ModeBFeedforward mode_b)
    : gains_(gains), name_(std::move(name)), mode_b_(mode_b) {
  ThrowIfInvalid(gains_);
}

void DissipativeTrackingController::SwitchingFunctions(double /*t*/, const State& r,
                                                       const State& x, double* s) const {
  const double eps = gains_.restitution;
  const double va = LyapunovA(r, x, gains_.P);
  s[0] = r(1);
  s[1] = LyapunovB(r, x, gains_.P, eps) - va;
  s[2] = LyapunovC(r, x, gains_.P, eps) - va;
}

bool DissipativeTrackingController::SwitchingRates(double /*t*/, const State& r, const State& x,
                                                   const State& r_dot, const State& x_dot,
                                                   double* s_dot) const {
  const double eps = gains_.restitution;
  const Eigen::Matrix2d& P = gains_.P;
  const double va_dot = 2.0 * (x - r).dot(P * (x_dot - r_dot));
  s_dot[0] = r_dot(1);
  s_dot[1] = 2.0 * (x + r / eps).dot(P * (x_dot + r_dot / eps)) - va_dot;
  s_dot[2] = 2.0 * (x / eps + r).dot(P * (x_dot / eps + r_dot)) - va_dot;
  return true;
}

int DissipativeTrackingController::ModeFromSigns(const int* signs) const {
  // (12): ties V_a = V_b (or V_c) and r2 = 0 go to the first case, as printed.
  if (signs[0] >= 0) return signs[1] >= 0 ? kModeA : kModeB;
  return signs[2] >= 0 ? kModeA : kModeC;
}

bool DissipativeTrackingController::Watches(int i, const int* signs) const {
  if (i == 0) return true;  // the sign of r2 always matters
  return i == 1 ? signs[0] >= 0 : signs[0] < 0;
}

double DissipativeTrackingController::Control(double /*t*/, const State& r, const State& x,
                                              const ModelTerms& terms, int mode) const {
  const double eps = gains_.restitution;
  const double reference_acceleration = terms.u_ff + terms.f_r;  // r̈ = f(t, r) + u_ff
  switch (mode) {
    case kModeB: {
      // ë_b = ẍ + r̈/ε must equal −K e_b: the feedforward needs the factor 1/ε.
      const double scale = mode_b_ == ModeBFeedforward::kCorrected ? 1.0 / eps : 1.0;
      return -terms.f_x - scale * reference_acceleration - Feedback(x + r / eps);
    }
    case kModeC:
      return -terms.f_x - eps * reference_acceleration - Feedback(x + eps * r);
    default:
      return -terms.f_x + reference_acceleration - Feedback(x - r);
  }
}

}  // namespace hytrack
