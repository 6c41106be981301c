#include "hytrack/models/standard_force.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

bool StandardForceParameters::IsValid(std::string* error) const {
  const char* kStruct = "StandardForceParameters";
  return CheckFinite(kStruct, "constant", constant, error) &&
         CheckNonNegative(kStruct, "stiffness", stiffness, error) &&
         CheckFinite(kStruct, "rest_position", rest_position, error) &&
         CheckNonNegative(kStruct, "damping", damping, error) &&
         CheckFinite(kStruct, "amplitude", amplitude, error) &&
         CheckNonNegative(kStruct, "frequency", frequency, error) &&
         CheckFinite(kStruct, "phase", phase, error);
}

StandardForce::StandardForce(const StandardForceParameters& parameters)
    : parameters_(parameters) {
  ThrowIfInvalid(parameters_);
}

StandardForce StandardForce::Gravity(double G) {
  StandardForceParameters p;
  p.constant = -G;
  return StandardForce(p);
}

double StandardForce::Value(double t, double x1, double x2, int /*piece*/) const {
  const StandardForceParameters& p = parameters_;
  double f = p.constant - p.stiffness * (x1 - p.rest_position) - p.damping * x2;
  if (p.amplitude != 0.0) f += p.amplitude * std::cos(p.frequency * t + p.phase);
  return f;
}

std::string StandardForce::Describe() const {
  const StandardForceParameters& p = parameters_;
  std::ostringstream s;
  s << "f = " << p.constant;
  if (p.stiffness != 0.0) s << " - " << p.stiffness << "*(x1 - " << p.rest_position << ")";
  if (p.damping != 0.0) s << " - " << p.damping << "*x2";
  if (p.amplitude != 0.0) {
    s << " + " << p.amplitude << "*cos(" << p.frequency << "*t + " << p.phase << ")";
  }
  return s.str();
}

}  // namespace hytrack
