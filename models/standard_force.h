#pragma once

#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

/// The forces a user of an impacting 1-DOF system reaches for first, as one smooth law:
///
///   f(t, x) = constant − stiffness·(x1 − rest_position) − damping·x2
///             + amplitude·cos(frequency·t + phase).
///
/// Constant gravity is `constant = −G`; a linear spring, a linear damper and harmonic forcing are
/// the other terms. All fields are per unit mass.
struct StandardForceParameters {
  double constant = 0.0;       ///< constant force, e.g. −G for gravity [m/s^2]
  double stiffness = 0.0;      ///< spring constant k ≥ 0 [1/s^2]
  double rest_position = 0.0;  ///< spring rest position [m]
  double damping = 0.0;        ///< damper constant c ≥ 0 [1/s]
  double amplitude = 0.0;      ///< harmonic forcing amplitude [m/s^2]
  double frequency = 0.0;      ///< harmonic forcing angular frequency ω ≥ 0 [rad/s]
  double phase = 0.0;          ///< harmonic forcing phase [rad]

  /// True when every field is finite and stiffness, damping, frequency are ≥ 0; otherwise
  /// false with "StandardForceParameters::field = value. Violated constraint: rule".
  bool IsValid(std::string* error) const;
};

/// The force of StandardForceParameters; smooth, no breakpoints.
class StandardForce final : public Force {
 public:
  /// @throws std::invalid_argument when `parameters` is not valid.
  explicit StandardForce(const StandardForceParameters& parameters);

  /// Constant gravity f = −G.
  static StandardForce Gravity(double G);

  double Value(double t, double x1, double x2, int piece) const override;
  /// Affine unless the harmonic term (which depends on t) is on.
  bool IsAffine() const override { return parameters_.amplitude == 0.0; }
  std::string Describe() const override;
  const StandardForceParameters& parameters() const { return parameters_; }

 private:
  StandardForceParameters parameters_;
};

}  // namespace hytrack
