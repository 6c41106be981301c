#pragma once

#include <memory>
#include <string>

#include "hytrack/controllers/tracking_controller.h"
#include "hytrack/models/plant.h"
#include "hytrack/models/reference_trajectory.h"
#include "hytrack/solver/implementation_options.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// Where the reference copy r of (6) comes from.
enum class ReferenceSource {
  kIntegrated,  ///< integrated with the plant as in (6): q = (r1, r2, x1, x2)
  kClosedForm,  ///< evaluated from a ReferenceTrajectory; CVODE integrates the plant only
};

/// "integrated" or "analytic".
std::string ToString(ReferenceSource source);
/// Parses "integrated" or "analytic" (also "closed-form"). @throws std::invalid_argument.
ReferenceSource ParseReferenceSource(const std::string& text);

/// The closed-loop extended system (6)–(7) on [t0, t_end]: the plant, the feedforward that
/// generates the reference, the reference's start (or closed form), the law and x(t0).
struct HybridProblem {
  std::shared_ptr<const Plant> plant;
  /// u_ff(t) of (7); null means 0.
  std::shared_ptr<const Force> feedforward;
  /// Required for kClosedForm; with kIntegrated it is used to measure the reference's drift.
  std::shared_ptr<const ReferenceTrajectory> closed_form_reference;
  std::shared_ptr<const TrackingController> controller;
  ReferenceSource reference_source = ReferenceSource::kIntegrated;
  State r0 = State::Zero();  ///< r(t0) for kIntegrated (ignored for kClosedForm)
  State x0 = State::Zero();  ///< x(t0), with x1 ≥ 0
  double t0 = 0.0;
  double t_end = 30.0;  ///< > t0
  /// How the law is implemented: sampled with a zero-order hold, delayed, saturated, noisy.
  ImplementationOptions implementation;
  /// The extended references for a law that asks for them
  /// (TrackingController::ExtendedReferenceRequest(), reference spreading); null means the
  /// simulator builds them for the run (BuildExtendedReference). Give them to share one table
  /// among many runs of the same reference (a sweep over x0).
  std::shared_ptr<const ExtendedReference> extended_reference;

  /// Checks presence of plant and controller, finite values, x(t0) ∈ C ∪ D, r(t0) ∈ C ∪ D,
  /// t_end > t0, and a closed form for kClosedForm.
  bool IsValid(std::string* error) const;

  /// Whether IntegrationMethod::kAffine applies: an integrated reference, and a force,
  /// feedforward and controller that declare themselves affine (Force::IsAffine(),
  /// TrackingController::IsAffine()). Otherwise false with the reason in *why.
  bool IsAffine(std::string* why) const;
};

/// The one rule of IntegrationMethod::kAffine: it runs `problem` only when problem.IsAffine().
/// Always true for the CVODE methods. Otherwise false with
/// "owner::field = affine. Violated constraint: …" naming what is not affine.
bool CheckMethodApplies(const HybridProblem& problem, IntegrationMethod method, const char* owner,
                        const char* field, std::string* error);

}  // namespace hytrack
