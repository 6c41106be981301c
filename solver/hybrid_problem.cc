#include "hytrack/solver/hybrid_problem.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

std::string ToString(ReferenceSource source) {
  return source == ReferenceSource::kClosedForm ? "analytic" : "integrated";
}

ReferenceSource ParseReferenceSource(const std::string& text) {
  if (text == "integrated") return ReferenceSource::kIntegrated;
  if (text == "analytic" || text == "closed-form") return ReferenceSource::kClosedForm;
  throw std::invalid_argument("reference = '" + text +
                              "'. Violated constraint: reference is integrated or analytic.");
}

bool HybridProblem::IsAffine(std::string* why) const {
  std::string reason;
  if (reference_source != ReferenceSource::kIntegrated) {
    reason = "the reference is analytic (its closed form depends on t); use reference: integrated";
  } else if (!plant->force().IsAffine()) {
    reason = "the force '" + plant->force().Describe() + "' is not affine and time-invariant";
  } else if (feedforward != nullptr && !feedforward->IsAffine()) {
    reason = "the feedforward '" + feedforward->Describe() + "' is not constant on its pieces";
  } else if (implementation.sampled()) {
    // Under a zero-order hold the input is constant between updates: only f matters.
  } else if (!controller->IsAffine()) {
    reason = "the controller '" + controller->Name() + "' is not affine";
  } else if (implementation.saturated()) {
    reason = "the continuous law is saturated (u_max), which is not affine; sample it "
             "(implementation.sample_period > 0) or use adams or bdf";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

bool CheckMethodApplies(const HybridProblem& problem, IntegrationMethod method, const char* owner,
                        const char* field, std::string* error) {
  std::string why;
  if (method != IntegrationMethod::kAffine || problem.IsAffine(&why)) return true;
  return Violation(owner, field, "affine",
                   "the model is affine and time-invariant between events; here " + why +
                       " (use adams or bdf)",
                   error);
}

bool HybridProblem::IsValid(std::string* error) const {
  const char* kStruct = "HybridProblem";
  if (!plant) return Violation(kStruct, "plant", "null", "a plant is given", error);
  if (!controller) return Violation(kStruct, "controller", "null", "a controller is given", error);
  if (reference_source == ReferenceSource::kClosedForm && !closed_form_reference) {
    return Violation(kStruct, "closed_form_reference", "null",
                     "a closed form is given when reference_source is analytic", error);
  }
  if (!CheckFinite(kStruct, "t0", t0, error) || !CheckFinite(kStruct, "t_end", t_end, error) ||
      !CheckFinite(kStruct, "x0[0]", x0(0), error) || !CheckFinite(kStruct, "x0[1]", x0(1), error) ||
      !CheckFinite(kStruct, "r0[0]", r0(0), error) || !CheckFinite(kStruct, "r0[1]", r0(1), error)) {
    return false;
  }
  if (!(t_end > t0)) {
    return Violation(kStruct, "t_end", FormatShortest(t_end), "t_end > t0", error);
  }
  if (x0(0) < 0.0) {
    return Violation(kStruct, "x0[0]", FormatShortest(x0(0)), "x0[0] >= 0 (the plant starts in C or D)", error);
  }
  if (!implementation.IsValid(error)) return false;
  if (reference_source == ReferenceSource::kIntegrated && r0(0) < 0.0) {
    return Violation(kStruct, "r0[0]", FormatShortest(r0(0)), "r0[0] >= 0 (the reference starts in C or D)",
                     error);
  }
  return true;
}

}  // namespace hytrack
