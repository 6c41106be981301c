#pragma once

/// @file
/// (internal) The probes AffineFlowIntegrator fits and checks with, shared by its two files.

#include <cmath>
#include <limits>

namespace hytrack::affine_flow {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();

// Probe directions of the affinity check: irrational, so no accident of the model cancels them.
// Beyond the first four: fractional parts of multiples of the golden ratio, alternating in sign.
inline constexpr double kCheckDirection[4] = {0.6180339887498949, -0.4142135623730950,
                                              0.7320508075688772, -0.2360679774997897};
inline double CheckDirection(int i) {
  if (i < 4) return kCheckDirection[i];
  const double f = std::fmod((i + 1) * 0.6180339887498949, 1.0);
  return (i % 2 == 0 ? 1.0 : -1.0) * (0.1 + 0.8 * f);
}
// Relative size a non-affine or time-dependent term must have to fail the check; rounding of the
// probes themselves is ~1e-15.
inline constexpr double kAffineTolerance = 1e-9;

}  // namespace hytrack::affine_flow
