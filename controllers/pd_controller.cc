#include "hytrack/controllers/pd_controller.h"

#include "hytrack/models/validation.h"

namespace hytrack {

PdController::PdController(const ControllerGains& gains) : gains_(gains) {
  ThrowIfInvalid(gains_);
}

double PdController::Control(double /*t*/, const State& r, const State& x,
                             const ModelTerms& terms, int /*mode*/) const {
  return -terms.f_x + (terms.u_ff + terms.f_r) - gains_.kp * (x(0) - r(0)) -
         gains_.kd * (x(1) - r(1));
}

}  // namespace hytrack
