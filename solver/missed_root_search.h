#pragma once

/// @file
/// Locates a root of a root function that a step-end sign check did not report: the function
/// has the sign it should have at `lo` and the crossed sign at `hi`, both inside the last step,
/// whose dense output gives the state in between.

#include <functional>
#include <vector>

#include "hytrack/solver/segment_integrator.h"

namespace hytrack {

/// g(t, y) of one root function.
using RootFunction = std::function<double(double t, const double* y)>;

struct MissedRoot {
  double t = 0.0;         ///< the root, at the right end of the final bracket (g has crossed there)
  std::vector<double> y;  ///< the dense-output state at t
};

/// Illinois (safeguarded secant) iteration on g(t, dense(t)) over [lo, hi], where g(lo) and
/// g(hi) have opposite signs (neither zero), to a few ulp of t. Returns false when the dense
/// output is not available there or g is not finite.
bool LocateMissedRoot(const SegmentIntegrator& integrator, int size, const RootFunction& g,
                      double lo, double g_lo, double hi, double g_hi, MissedRoot* root);

}  // namespace hytrack
