#pragma once

/// @file
/// The interface every tracking law implements. A law may switch between modes (law (12) does);
/// the simulator locks the mode inside each CVODE segment and locates the end of a mode as a root
/// of the law's smooth switching functions, so Control() is smooth in (t, r, x) for a fixed mode.

#include <limits>
#include <string>

#include "hytrack/controllers/extended_reference.h"
#include "hytrack/controllers/impact_history.h"
#include "hytrack/models/force.h"

namespace hytrack {

/// The model terms a law may use, evaluated by the simulator with the segment's frozen force and
/// feedforward pieces: f(t, r), f(t, x) and u_ff(t) of (7).
struct ModelTerms {
  double f_r = 0.0;   ///< f(t, r) [m/s^2]
  double f_x = 0.0;   ///< f(t, x) [m/s^2]
  double u_ff = 0.0;  ///< u_ff(t) [m/s^2]
  /// The impacts so far and the extended references (the simulator's; null outside a run).
  const ImpactHistory* history = nullptr;
};

/// A tracking law u(t, r, x) for the extended system (6), possibly switched: its mode is a
/// function of the signs of smooth switching functions, which the simulator locates as roots and
/// freezes between them. Implementations must be stateless and thread-safe (const).
class TrackingController {
 public:
  virtual ~TrackingController() = default;

  /// The registry name, e.g. "dissipative".
  virtual std::string Name() const = 0;

  /// The restitution coefficient the law assumes (may differ from the plant's).
  virtual double Restitution() const = 0;

  /// Number of smooth switching functions s_i(t, r, x); 0 for a law without modes.
  virtual int NumSwitchingFunctions() const { return 0; }

  /// Writes s_0 … s_{n−1} at (t, r, x). Their signs determine the mode via ModeFromSigns().
  virtual void SwitchingFunctions(double t, const State& r, const State& x, double* s) const;

  /// Writes ṡ_0 … ṡ_{n−1} at (t, r, x) along the field (ṙ, ẋ), i.e. the directional derivative
  /// ∂s_i/∂t + ∇_r s_i · ṙ + ∇_x s_i · ẋ, and returns true. The simulator needs it to continue
  /// sliding motions on a switching surface (Filippov, HybridSimulator) and to find switching
  /// roots that a step-end sign check misses (it watches ṡ_i for the extrema of s_i). The default
  /// returns false: the law still runs, its switching roots are certified with a finite
  /// difference of s_i instead, and a sliding motion on one of its surfaces ends the run with
  /// status chattering.
  virtual bool SwitchingRates(double t, const State& r, const State& x, const State& r_dot,
                              const State& x_dot, double* s_dot) const;

  /// The mode for the given signs (each +1 or −1; a value that is exactly zero counts as the
  /// sign it takes just after the current time, see the simulator).
  virtual int ModeFromSigns(const int* signs) const;

  /// The mode for the given signs when the law is in mode `current` (−1 when it has none yet, at
  /// the start). A law with memory (hysteresis: leave a mode at another threshold than the one
  /// that entered it) overrides this; the default ignores `current` and calls ModeFromSigns().
  /// The simulator calls it at every switching root, impact, restart and sample.
  virtual int NextMode(const int* signs, int current) const;

  /// Whether s_i can end the current mode given the current signs; unwatched functions are
  /// masked from CVODE's root finding so that they cause no restarts.
  virtual bool Watches(int i, const int* signs) const;

  /// The control input u(t, r, x) in mode `mode` [m/s^2].
  virtual double Control(double t, const State& r, const State& x, const ModelTerms& terms,
                         int mode) const = 0;

  /// True for the laws (12) whose P, k_p, k_d must satisfy Theorem 2 (P = Pᵀ ≻ 0 and the
  /// LMI (13)); the applications check those conditions before running such a law.
  virtual bool RequiresTheoremTwo() const { return false; }

  /// True when Control() is, in every mode, an affine function of (r, x) and of the terms
  /// f(t, r), f(t, x), u_ff that does not depend on t otherwise; with affine forces the closed
  /// loop can then run with IntegrationMethod::kAffine. The default is false.
  virtual bool IsAffine() const { return false; }

  /// True for a law whose mode follows the impact history (reference spreading: which copy has
  /// jumped, and when the plant's impact was detected) instead of switching functions. The
  /// simulator then takes the mode from HistoryMode() at t0, at every impact and at every
  /// NextHistoryTime(), logs each change as a mode switch, and passes the history to Control()
  /// in ModelTerms::history. Such a law has no switching functions. The default is false.
  virtual bool UsesImpactHistory() const { return false; }
  /// The mode at time t after the events of `history` (UsesImpactHistory() laws).
  virtual int HistoryMode(double /*t*/, const ImpactHistory& /*history*/) const { return 0; }
  /// The next time after t at which HistoryMode() may change without an impact (a delayed
  /// detection, the end of a window); +infinity when none. The simulator stops there.
  virtual double NextHistoryTime(double /*t*/, const ImpactHistory& /*history*/) const {
    return std::numeric_limits<double>::infinity();
  }
  /// The extended references the law tracks (reference spreading), or null (default) when it
  /// needs none. The simulator builds them for the run when HybridProblem::extended_reference is
  /// not given.
  virtual const ExtensionRequest* ExtendedReferenceRequest() const { return nullptr; }

  /// A short name of a mode for reports; the default is "a", "b", "c", … .
  virtual std::string ModeName(int mode) const;

  /// Convenience: the mode at (t, r, x), zero-valued switching functions counting as positive.
  int SelectMode(double t, const State& r, const State& x) const;
};

}  // namespace hytrack
