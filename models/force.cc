#include "hytrack/models/force.h"


namespace hytrack {

int Force::Piece(double /*t_begin*/, double /*t_end*/) const { return 0; }

double Force::NextBreakpoint(double /*t*/) const {
  return std::numeric_limits<double>::infinity();
}

}  // namespace hytrack
