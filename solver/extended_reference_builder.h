#pragma once

/// @file
/// Builds the extended references (controllers/extended_reference.h) of a problem's reference.

#include <memory>

#include "hytrack/controllers/extended_reference.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// The extended references of `problem`'s reference for `request`, for every reference impact
/// in [t0, t_end + Δ]:
///  - the impacts: from the closed form (ExtensionSource::kAnalytic, or kAuto with an analytic
///    reference: Reference::ImpactTime, the flights EvaluateOnFlight continued), or from the
///    reference integrated under u_ff by Simulator with `options` (kIntegrated, or kAuto with an
///    integrated reference), which locates its impacts as in every run;
///  - Δ = request.window, or request.window_fraction × the shortest interval between
///    consecutive reference impacts in [t0, t_end] (with one impact there: between t0 and it;
///    with none: t_end − t0);
///  - each extension: the analytic flight itself, or the flow q̈ = M(q)⁻¹(u_ff − h(t, q, v)) from
///    the impact's pre-impact state forwards (ante) or its post-impact state backwards (post),
///    integrated by the classical Runge–Kutta method (exact for (15)'s parabolas), split at the
///    model's breakpoints. The feedforward keeps the piece its flight has just before (ante) or
///    just after (post) t_k, probed 10⁻⁶ s (relative) away from t_k; the model keeps its own
///    pieces in time.
/// @throws std::invalid_argument for an invalid request, a problem without a reference, or an
///         analytic source without a closed form.
std::shared_ptr<const ExtendedReference> BuildExtendedReference(const HybridProblem& problem,
                                                                const SimulatorOptions& options,
                                                                const ExtensionRequest& request);

}  // namespace hytrack
