#pragma once

/// @file
/// One closed-loop run of the extended system (6)–(7) for a model of any n: the model, the
/// reference and where it comes from, the law, the plant's initial state, the horizon and how
/// the law is implemented. Without a reference the plant runs alone (u from a law that reads
/// only t, q, v, or u = 0). Simulator runs it; SimulationResult is what it returns.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/extended_reference.h"
#include "hytrack/controllers/tracking_law.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/reference.h"
#include "hytrack/solver/implementation_options.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// Where the reference copy r of (6) comes from.
enum class ReferenceSource {
  kIntegrated,  ///< integrated with the plant as in (6) from r(t0) under u_ff
  kClosedForm,  ///< evaluated from the reference's closed form; the integrator carries the plant only
};

/// "integrated" or "analytic".
std::string ToString(ReferenceSource source);
/// Parses "integrated" or "analytic" (also "closed-form"). @throws std::invalid_argument.
ReferenceSource ParseReferenceSource(const std::string& text);

struct HybridProblem {
  std::shared_ptr<const MechanicalModel> model;
  /// The reference r of (6); null: the plant alone (no reference copy, no j_r).
  std::shared_ptr<const Reference> reference;
  ReferenceSource reference_source = ReferenceSource::kIntegrated;
  /// r(t0) of the integrated copy (n entries each); empty: the closed form at t0.
  Eigen::VectorXd r_q0, r_v0;
  /// The law; null: u = 0.
  std::shared_ptr<const TrackingLaw> law;
  /// x(t0) = (q0, v0), n entries each, with g_N(q0) ≥ 0.
  Eigen::VectorXd q0, v0;
  double t0 = 0.0;
  double t_end = 30.0;  ///< > t0
  /// α [1/s] of persistent contact's constraint stabilisation γ̇ = −2αγ − α² g_N (Baumgarte):
  /// drift of g_N and γ = W v decays like e^{−αt} under CVODE; ≥ 0. The exact flow needs none.
  double contact_stabilization = 10.0;
  /// How the law is implemented: sampled with a zero-order hold, delayed, saturated, noisy.
  ImplementationOptions implementation;
  /// The extended references for a law that asks for them (TrackingLaw::
  /// ExtendedReferenceRequest(), reference spreading); null: the simulator builds them for the
  /// run (BuildExtendedReference). Give them to share one table among many runs of the same
  /// reference (a sweep over x0).
  std::shared_ptr<const ExtendedReference> extended_reference;

  int num_dofs() const { return model ? model->num_dofs() : 0; }
  bool has_reference() const { return reference != nullptr; }

  /// The model given with n ≤ kMaxDofs; the reference (when given) of the model's n, with a
  /// closed form for kClosedForm or for kIntegrated without r(t0); a law that needs a reference
  /// only with one; q0, v0 (and r_q0, r_v0 when given) of length n and finite; g_N(q0) ≥ 0 and
  /// g_N(r_q0) ≥ 0 to 1e-12; M(q0) symmetric positive definite; t_end > t0; the implementation
  /// valid for the model's inputs. Messages name the field.
  bool IsValid(std::string* error) const;

  /// Whether IntegrationMethod::kAffine applies: an affine model, a law declared affine (or
  /// sampled), no saturation of a continuous law, and a reference the method can carry (the
  /// integrated copy under a u_ff constant on its pieces, or the generated periodic reference
  /// through its time basis). Otherwise false with the reason in *why.
  bool IsAffine(std::string* why) const;

  /// Under method affine, whether the reference enters through ReferenceTimeBasis (its flights
  /// as polynomials in the time since the flight began): the closed form, or the integrated copy
  /// under a u_ff that varies within a piece.
  bool NeedsReferenceTimeBasis() const {
    return reference && !(reference_source == ReferenceSource::kIntegrated && reference->FeedforwardConstantOnPieces());
  }
};

/// The one rule of IntegrationMethod::kAffine: it runs `problem` only when problem.IsAffine().
/// Always true for the CVODE methods. Otherwise false with
/// "owner::field = affine. Violated constraint: …" naming what is not affine.
bool CheckMethodApplies(const HybridProblem& problem, IntegrationMethod method, const char* owner,
                        const char* field, std::string* error);

}  // namespace hytrack
