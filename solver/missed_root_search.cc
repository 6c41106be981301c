#include "hytrack/solver/missed_root_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hytrack {

bool LocateMissedRoot(const SegmentIntegrator& integrator, int size, const RootFunction& g,
                      double lo, double g_lo, double hi, double g_hi, MissedRoot* root) {
  const double tolerance = 4.0 * std::numeric_limits<double>::epsilon() *
                           std::max(std::abs(lo), std::abs(hi));
  std::vector<double> state(static_cast<std::size_t>(size));
  double* y = state.data();
  root->y.resize(state.size());
  if (!integrator.Dense(hi, y)) return false;
  std::copy(y, y + size, root->y.begin());
  double weight_lo = 1.0, weight_hi = 1.0;
  int kept_lo = 0, kept_hi = 0;
  for (int iteration = 0; iteration < 200 && hi - lo > tolerance; ++iteration) {
    const double a = weight_lo * g_lo, b = weight_hi * g_hi;
    double t = hi - b * (hi - lo) / (b - a);
    const double margin = 0.25 * tolerance;
    t = std::clamp(t, lo + margin, hi - margin);
    if (!(t > lo && t < hi)) break;
    if (!integrator.Dense(t, y)) return false;
    const double value = g(t, y);
    if (!std::isfinite(value)) return false;
    if (value == 0.0 || (value > 0.0) != (g_lo > 0.0)) {  // crossed at or before t
      hi = t;
      g_hi = value;
      std::copy(y, y + size, root->y.begin());
      ++kept_lo;
      kept_hi = 0;
      weight_hi = 1.0;
      weight_lo = kept_lo >= 2 ? 0.5 * weight_lo : 1.0;
    } else {
      lo = t;
      g_lo = value;
      ++kept_hi;
      kept_lo = 0;
      weight_lo = 1.0;
      weight_hi = kept_hi >= 2 ? 0.5 * weight_hi : 1.0;
    }
  }
  root->t = hi;
  return true;
}

}  // namespace hytrack
