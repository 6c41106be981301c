#include "hytrack/models/impact_configuration.h"

#include <cmath>
#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

bool ImpactConfigurationOptions::IsValid(std::string* error) const {
  const char* k = "ImpactConfigurationOptions";
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    return Violation(k, "tolerance", FormatShortest(tolerance), "tolerance > 0 and finite", error);
  }
  if (max_iterations < 1) return Violation(k, "max_iterations", std::to_string(max_iterations), "max_iterations >= 1", error);
  return true;
}

ImpactConfiguration SolveImpactConfiguration(const MechanicalModel& model, const Eigen::VectorXd& guess,
                                             const ImpactConfigurationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (guess.size() != model.num_dofs() || !guess.allFinite()) {
    throw std::invalid_argument("guess = " + FormatVector(guess) + ". Violated constraint: " +
                                std::to_string(model.num_dofs()) + " finite numbers (the model's n)");
  }
  ImpactConfiguration r;
  r.q = guess;
  r.gap = model.CalcGap(r.q);
  model.CalcGapJacobian(r.q, &r.W);
  while (!(std::fabs(r.gap) <= options.tolerance) && r.iterations < options.max_iterations) {
    const double norm2 = r.W.squaredNorm();
    if (!(norm2 > 1e-24)) break;  // W = 0: no direction to the constraint
    const Eigen::VectorXd step = -(r.gap / norm2) * r.W.transpose();
    double scale = 1.0;
    Eigen::VectorXd next = r.q + step;
    double next_gap = model.CalcGap(next);
    // Halve a step that overshoots into a larger |g_N| (the constraint's curvature).
    while (!(std::fabs(next_gap) < std::fabs(r.gap)) && scale > 1e-6) {
      scale *= 0.5;
      next = r.q + scale * step;
      next_gap = model.CalcGap(next);
    }
    ++r.iterations;
    if (!(std::fabs(next_gap) < std::fabs(r.gap))) break;  // stalled
    r.q = next;
    r.gap = next_gap;
    model.CalcGapJacobian(r.q, &r.W);
  }
  r.converged = std::fabs(r.gap) <= options.tolerance;
  return r;
}

}  // namespace hytrack
