#include "hytrack/solver/simulation_result.h"

#include <sstream>

namespace hytrack {

std::string ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kReachedEnd: return "reached_end";
    case SimulationStatus::kReferenceViolatesAssumption1: return "reference_violates_assumption_1";
    case SimulationStatus::kChattering: return "chattering";
    case SimulationStatus::kEventLimit: return "event_limit";
    case SimulationStatus::kSolverFailure: return "solver_failure";
    case SimulationStatus::kModelFailure: return "model_failure";
    case SimulationStatus::kInterrupted: return "interrupted";
  }
  return "unknown";
}

std::vector<double> SimulationResult::ImpactTimes(EventCopy copy) const {
  return copy == EventCopy::kReference ? arc.ReferenceImpactTimes() : arc.PlantImpactTimes();
}

std::string SimulationResult::BriefReport() const {
  std::ostringstream s;
  s << ToString(status) << " at t = " << end_time << ": " << reference_jumps
    << " reference impacts, " << plant_jumps << " plant impacts, " << mode_switches
    << " mode switches, " << stats.steps << " steps";
  if (!message.empty()) s << " (" << message << ")";
  return s.str();
}

}  // namespace hytrack
