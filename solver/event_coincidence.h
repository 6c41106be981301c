#pragma once

/// @file
/// When two event times of a hybrid run are the same time.

#include <algorithm>
#include <cmath>
#include <limits>

namespace hytrack {

/// Times closer than this are the same event time: rounding of breakpoints computed as k·T + a.
/// Kept at a few dozen ulp so that merging a root with a nearby stop time never re-phases the
/// solution (a wider window would, e.g., snap the integrated reference back onto (14)'s period
/// and hide its phase drift).
inline double Coincidence(double t) {
  return 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
}

}  // namespace hytrack
