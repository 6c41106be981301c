#include "hytrack/models/plant.h"

#include <stdexcept>
#include <utility>

#include "hytrack/models/validation.h"

namespace hytrack {

Plant::Plant(std::shared_ptr<const Force> force, double restitution)
    : force_(std::move(force)), restitution_(restitution) {
  if (!force_) throw std::invalid_argument("Plant::force is null. Violated constraint: a force is given.");
  std::string error;
  if (!CheckInHalfOpen("Plant", "restitution", restitution_, 0.0, 1.0, &error)) {
    throw std::invalid_argument(error);
  }
}

}  // namespace hytrack
