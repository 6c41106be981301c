#include "hytrack/solver/sliding_motion.h"

#include <limits>

namespace hytrack {

SurfaceKind ClassifySurface(const SurfaceRates& rates) {
  if (rates.positive < 0.0 && rates.negative > 0.0) return SurfaceKind::kAttractive;
  if (rates.positive > 0.0 && rates.negative < 0.0) return SurfaceKind::kRepelling;
  return SurfaceKind::kTransversal;
}

double SlidingWeight(double s, const SurfaceRates& rates, double stabilization) {
  const double spread = rates.positive - rates.negative;
  if (spread == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return (-stabilization * s - rates.negative) / spread;
}

}  // namespace hytrack
