#include "hytrack/solver/mechanical_problem.h"

#include <string>
#include <utility>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

using Eigen::VectorXd;


bool MechanicalImplementation::IsValid(int n, int num_inputs, std::string* error) const {
  const char* k = "MechanicalImplementation";
  if (!CheckNonNegative(k, "sample_period", sample_period, error) || !CheckNonNegative(k, "delay", delay, error)) {
    return false;
  }
  if (delay > sample_period) {
    return Violation(k, "delay", FormatShortest(delay),
                     "0 <= delay <= sample_period = " + FormatShortest(sample_period) + " (0 when continuous)", error);
  }
  if (u_max.size() > 0) {
    if (u_max.size() != num_inputs) {
      return Violation(k, "u_max", FormatVector(u_max), "one bound per input (" + std::to_string(num_inputs) + ")", error);
    }
    if (!(u_max.array() > 0.0).all()) return Violation(k, "u_max", FormatVector(u_max), "every bound > 0", error);
  }
  if (noise_std.size() > 0) {
    if (noise_std.size() != 2 * n) {
      return Violation(k, "noise_std", FormatVector(noise_std), "2n = " + std::to_string(2 * n) + " deviations (q1..qn, v1..vn)", error);
    }
    if (!noise_std.allFinite() || !(noise_std.array() >= 0.0).all()) {
      return Violation(k, "noise_std", FormatVector(noise_std), "every deviation finite and >= 0", error);
    }
    if ((noise_std.array() > 0.0).any() && !sampled()) {
      return Violation(k, "noise_std", FormatVector(noise_std),
                       "noise only with sample_period > 0 (the law reads the state at samples)", error);
    }
  }
  return true;
}

bool MechanicalProblem::IsValid(std::string* error) const {
  const char* k = "MechanicalProblem";
  if (!model) return Violation(k, "model", "null", "a model", error);
  if (!reference) return Violation(k, "reference", "null", "a reference", error);
  if (!law) return Violation(k, "law", "null", "a tracking law", error);
  const int n = model->num_dofs();
  if (reference->num_dofs() != n) {
    return Violation(k, "reference", "one of " + std::to_string(reference->num_dofs()) + " DOF", "n = " + std::to_string(n) + " as the model", error);
  }
  for (const auto& [name, x] : {std::pair<const char*, const VectorXd*>{"q0", &q0}, {"v0", &v0}}) {
    if (x->size() != n) {
      return Violation(k, name, "a vector of length " + std::to_string(x->size()), "length n = " + std::to_string(n), error);
    }
    if (!x->allFinite()) return Violation(k, name, FormatVector(*x), "finite", error);
  }
  if (!CheckFinite(k, "t0", t0, error) || !CheckFinite(k, "t_end", t_end, error)) return false;
  if (!(t_end > t0)) return Violation(k, "t_end", FormatShortest(t_end), "t_end > t0", error);
  if (!CheckNonNegative(k, "contact_stabilization", contact_stabilization, error)) return false;
  if (!implementation.IsValid(n, model->num_inputs(), error)) return false;
  const double gap = model->CalcGap(q0);
  if (gap < -1e-12) {
    return Violation(k, "q0", FormatVector(q0), "outside the constraint: g_N(q0) >= 0 (it is " + FormatShortest(gap) + ")", error);
  }
  Eigen::MatrixXd M;
  model->CalcMassMatrix(q0, &M);
  return CheckMassMatrix(M, std::string(k) + "::q0: M(q0)", error);
}

std::vector<double> MechanicalResult::ImpactTimes(EventCopy copy) const {
  std::vector<double> times;
  for (const MechanicalEvent& e : events) {
    if (e.kind == EventKind::kImpact && (e.copy == copy || e.copy == EventCopy::kBoth)) times.push_back(e.t);
  }
  return times;
}

}  // namespace hytrack
