#include "hytrack/models/force.h"

#include <cmath>

namespace hytrack {

int Force::Piece(double /*t_begin*/, double /*t_end*/) const { return 0; }

double Force::NextBreakpoint(double /*t*/) const {
  return std::numeric_limits<double>::infinity();
}

double Force::ValueAt(double t, const State& x) const {
  const double next = NextBreakpoint(t);
  const double end = std::isfinite(next) ? next : t + 1.0;
  return Value(t, x(0), x(1), Piece(t, end));
}

}  // namespace hytrack
