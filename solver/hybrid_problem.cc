#include "hytrack/solver/hybrid_problem.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "hytrack/controllers/law_vector.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/reference_time_basis.h"

namespace hytrack {

std::string ToString(ReferenceSource source) {
  return source == ReferenceSource::kClosedForm ? "analytic" : "integrated";
}

ReferenceSource ParseReferenceSource(const std::string& text) {
  if (text == "integrated") return ReferenceSource::kIntegrated;
  if (text == "analytic" || text == "closed-form") return ReferenceSource::kClosedForm;
  throw std::invalid_argument("reference = '" + text + "'. Violated constraint: reference is integrated or analytic.");
}

bool HybridProblem::IsValid(std::string* error) const {
  const char* k = "HybridProblem";
  if (!model) return Violation(k, "model", "null", "a model", error);
  const int n = model->num_dofs();
  if (n < 1 || n > kMaxDofs) {
    return Violation(k, "model", model->Describe() + " with n = " + std::to_string(n),
                     "1 <= n <= " + std::to_string(kMaxDofs) + " (the most degrees of freedom the simulator takes)", error);
  }
  if (law && law->NeedsReference() && !reference) {
    return Violation(k, "reference", "null",
                     "a reference for law '" + law->Name() +
                         "' (it tracks one; without a reference only a law that reads t, q and v alone runs)",
                     error);
  }
  if (reference) {
    if (reference->num_dofs() != n) {
      return Violation(k, "reference", "one of " + std::to_string(reference->num_dofs()) + " DOF",
                       "n = " + std::to_string(n) + " as the model", error);
    }
    if (reference_source == ReferenceSource::kClosedForm && !reference->HasClosedForm()) {
      return Violation(k, "reference_source", "analytic", "a reference with a closed form (this one is its feedforward alone)",
                       error);
    }
    const bool start_given = r_q0.size() > 0 || r_v0.size() > 0;
    if (reference_source == ReferenceSource::kIntegrated && !start_given && !reference->HasClosedForm()) {
      return Violation(k, "r_q0", "empty", "r(t0) for a reference without a closed form", error);
    }
    if (start_given) {
      for (const auto& [name, x] : {std::pair<const char*, const Eigen::VectorXd*>{"r_q0", &r_q0}, {"r_v0", &r_v0}}) {
        if (x->size() != n) {
          return Violation(k, name, "a vector of length " + std::to_string(x->size()), "length n = " + std::to_string(n), error);
        }
        if (!x->allFinite()) return Violation(k, name, FormatVector(*x), "finite", error);
      }
      const double gap = model->CalcGap(r_q0);
      if (gap < -1e-12) {
        return Violation(k, "r_q0", FormatVector(r_q0),
                         "outside the constraint: g_N(r_q0) >= 0 (it is " + FormatShortest(gap) + ")", error);
      }
    }
  }
  for (const auto& [name, x] : {std::pair<const char*, const Eigen::VectorXd*>{"q0", &q0}, {"v0", &v0}}) {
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
  if (!(gap >= -1e-12)) {
    return Violation(k, "q0", FormatVector(q0), "outside the constraint: g_N(q0) >= 0 (it is " + FormatShortest(gap) + ")",
                     error);
  }
  Eigen::MatrixXd M;
  model->CalcMassMatrix(q0, &M);
  return CheckMassMatrix(M, std::string(k) + "::q0: M(q0)", error);
}

bool HybridProblem::IsAffine(std::string* why) const {
  std::string reason;
  if (!model->IsAffine()) {
    reason = "the model '" + model->Describe() + "' is not";
  } else if (reference && NeedsReferenceTimeBasis() &&
             dynamic_cast<const PeriodicImpactingReference*>(reference.get()) == nullptr) {
    reason = reference_source == ReferenceSource::kClosedForm
                 ? "the reference is analytic (its closed form depends on t); use reference: integrated"
                 : "the feedforward of '" + reference->Describe() + "' is not constant on its pieces";
  } else if (implementation.sampled()) {
    // Under a zero-order hold the input is constant between updates: only the model matters.
  } else if (law && !law->IsAffine()) {
    reason = "the law '" + law->Name() + "' is not affine";
  } else if (implementation.saturated()) {
    reason = "the continuous law is saturated (u_max), which is not affine; sample it "
             "(implementation.sample_period > 0)";
  }
  if (reason.empty()) {
    const int n = model->num_dofs();
    const int size = (reference && reference_source == ReferenceSource::kIntegrated ? 4 : 2) * n +
                     (NeedsReferenceTimeBasis() ? ReferenceTimeBasis::kSize : 0);
    if (size > 16) reason = std::to_string(size) + " states, more than the exact flow's 16";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

bool CheckMethodApplies(const HybridProblem& problem, IntegrationMethod method, const char* owner, const char* field,
                        std::string* error) {
  std::string why;
  if (method != IntegrationMethod::kAffine || problem.IsAffine(&why)) return true;
  return Violation(owner, field, "affine",
                   "the model is affine and time-invariant between events; here " + why + ". Use adams or bdf", error);
}

}  // namespace hytrack
