#include "hytrack/models/callable_force.h"

#include <stdexcept>
#include <utility>

namespace hytrack {

CallableForce::CallableForce(Function function, std::string description)
    : function_(std::move(function)), description_(std::move(description)) {
  if (!function_) throw std::invalid_argument("CallableForce: the function is empty");
}

double CallableForce::Value(double t, double x1, double x2, int /*piece*/) const {
  return function_(t, x1, x2);
}

}  // namespace hytrack
