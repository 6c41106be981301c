#pragma once

/// @file
/// The interface every tracking law implements, for a model of any n: u(t, r, x) for the
/// extended system (6), possibly switched. The simulator freezes the law's mode on each
/// segment and locates the end of a mode as a root of the law's smooth switching functions, so
/// Control() must be smooth in (t, r, x) for a fixed mode.

#include <limits>
#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/extended_reference.h"
#include "hytrack/controllers/impact_history.h"
#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// What a law reads at one evaluation: the time, the reference (r_q, r_v) with its
/// acceleration r_a, the plant (q, v) and its model terms M(q), h(t, q, v), which the simulator
/// computes once for the flow and shares. For n = 1 and the paper's plant (OneDofPlant):
/// r = (r_q, r_v), x = (q, v), f(t, x) = −h and r̈ = f(t, r) + u_ff = r_a.
struct LawInput {
  /// Each argument must outlive the input (it is viewed, not copied): vectors, not expressions.
  LawInput(double time, const ConstVectorRef& reference_q, const ConstVectorRef& reference_v,
           const ConstVectorRef& reference_a, const ConstVectorRef& plant_q, const ConstVectorRef& plant_v,
           const Eigen::Ref<const Eigen::MatrixXd>& mass, const ConstVectorRef& bias, const MechanicalModel& m,
           const ImpactHistory& impacts, bool reference = true)
      : LawInput(time, reference_q.data(), reference_v.data(), reference_a.data(), plant_q.data(), plant_v.data(),
                 mass.data(), bias.data(), static_cast<int>(plant_q.size()), m, impacts, reference) {}
  /// The same from the n entries at each pointer (M: n × n, column-major), as the simulator
  /// passes its fixed-size vectors.
  LawInput(double time, const double* reference_q, const double* reference_v, const double* reference_a,
           const double* plant_q, const double* plant_v, const double* mass, const double* bias, int n,
           const MechanicalModel& m, const ImpactHistory& impacts, bool reference = true)
      : t(time), r_q(reference_q, n), r_v(reference_v, n), r_a(reference_a, n), q(plant_q, n), v(plant_v, n),
        M(mass, n, n), h(bias, n), model(m), history(impacts), has_reference(reference) {}

  double t;
  /// The reference's position, velocity and acceleration (n each); NaN when the run has no
  /// reference (has_reference false).
  Eigen::Map<const Eigen::VectorXd> r_q, r_v, r_a;
  /// The plant's state (n each).
  Eigen::Map<const Eigen::VectorXd> q, v;
  /// M(q) (n × n) and h(t, q, v) of the plant, on the segment's piece.
  Eigen::Map<const Eigen::MatrixXd> M;
  Eigen::Map<const Eigen::VectorXd> h;
  /// The model, on the segment's piece (for terms at other states, e.g. h at the reference).
  const MechanicalModel& model;
  /// The impacts so far (and the extended references when the law asked for them).
  const ImpactHistory& history;
  bool has_reference;
};

/// A tracking law, possibly switched: its mode is a function of the signs of smooth switching
/// functions, which the simulator locates as roots and freezes between them. Implementations
/// must be stateless and thread-safe (const). Adding one is a class and, to select it by name,
/// one ControllerRegistry::Register call (docs/guide/own-laws.md).
class TrackingLaw {
 public:
  virtual ~TrackingLaw() = default;

  /// The registry name, e.g. "dissipative".
  virtual std::string Name() const = 0;

  /// The restitution coefficient the law assumes (may differ from the plant's); NaN for a law
  /// that assumes none (PD).
  virtual double Restitution() const { return std::numeric_limits<double>::quiet_NaN(); }

  /// False for a law that reads only t, q and v (and the model terms): it can run on a plant
  /// without a reference. True (the default) for laws that track one.
  virtual bool NeedsReference() const { return true; }

  /// The input u (model.num_inputs() entries) in mode `mode`, written into `u`.
  virtual void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const = 0;

  /// Number of smooth switching functions s_i(t, r, x); 0 for a law without modes.
  virtual int NumSwitchingFunctions() const { return 0; }
  /// Writes s_0 … s_{k−1}. Their signs determine the mode via NextMode().
  virtual void SwitchingFunctions(const LawInput& /*in*/, double* /*s*/) const {}
  /// Writes ṡ_0 … ṡ_{k−1} along the motion with the reference's acceleration in.r_a and the
  /// plant's `a` (∂s/∂t included) and returns true. The simulator needs them to continue
  /// sliding motions on a switching surface (Filippov) and to find switching roots a step-end
  /// sign check misses. The default returns false: the law still runs, its roots are certified
  /// with a finite difference of s instead, and a sliding motion on one of its surfaces ends
  /// the run with status chattering.
  virtual bool SwitchingRates(const LawInput& /*in*/, const ConstVectorRef& /*a*/, double* /*s_dot*/) const {
    return false;
  }
  /// Whether SwitchingFunctions() reads in.r_a, in.M or in.h. False lets the simulator skip
  /// computing them where it needs only the switching functions (they are NaN then); the
  /// default is true.
  virtual bool SwitchingFunctionsReadTerms() const { return true; }
  /// SwitchingFunctions() and SwitchingRates() at one input, as the simulator's root functions
  /// ask for them together; a law may override it to share their work. Returns what
  /// SwitchingRates() returns.
  virtual bool SwitchingValuesAndRates(const LawInput& in, const ConstVectorRef& a, double* s, double* s_dot) const {
    SwitchingFunctions(in, s);
    return SwitchingRates(in, a, s_dot);
  }
  /// The mode for the signs (each +1 or −1; a value that is exactly zero counts as the sign it
  /// takes just after the current time, see the simulator).
  virtual int ModeFromSigns(const int* /*signs*/) const { return 0; }
  /// The mode for the signs when the law is in mode `current` (−1 at the start, before it has
  /// one). A law with memory (hysteresis) overrides it; the default is ModeFromSigns(). The
  /// simulator calls it wherever it selects a mode.
  virtual int NextMode(const int* signs, int /*current*/) const { return ModeFromSigns(signs); }
  /// Whether s_i can end the current mode given the current signs; unwatched functions are no
  /// root functions, so they cause no restarts. All by default.
  virtual bool Watches(int /*i*/, const int* /*signs*/) const { return true; }
  /// A short name of a mode for reports; the default is "a", "b", "c", … .
  virtual std::string ModeName(int mode) const { return std::string(1, static_cast<char>('a' + mode)); }

  /// True for a law whose mode follows the impact history (reference spreading: which copy has
  /// jumped, and when the plant's impact was detected) instead of switching functions. The
  /// simulator then takes the mode from HistoryMode() at t0, at every impact, at samples and at
  /// NextHistoryTime(), and logs each change as a mode switch. The default is false.
  virtual bool UsesImpactHistory() const { return false; }
  virtual int HistoryMode(double /*t*/, const ImpactHistory& /*history*/) const { return 0; }
  /// The next time after t at which HistoryMode() may change without an impact (a delayed
  /// detection, the end of a window); +infinity when none. The simulator stops there.
  virtual double NextHistoryTime(double /*t*/, const ImpactHistory& /*history*/) const {
    return std::numeric_limits<double>::infinity();
  }
  /// The extended references the law tracks (reference spreading), or null (default). The
  /// simulator builds them for the run when HybridProblem::extended_reference is not given.
  virtual const ExtensionRequest* ExtendedReferenceRequest() const { return nullptr; }

  /// The first time after t at which Control() jumps in t (a push that starts at t = 2);
  /// +infinity (default) for a law that is smooth in t. The simulator stops there, and on each
  /// segment it evaluates the law at times inside the segment's open interval, so that the
  /// piece between two breakpoints is the one the segment integrates, whichever side the law's
  /// own comparison puts the breakpoint on.
  virtual double NextBreakpoint(double /*t*/) const { return std::numeric_limits<double>::infinity(); }

  /// True when Control() is, in every mode, affine in (r_q, r_v, r_a, q, v, h) with constant
  /// coefficients whenever the model is affine (MechanicalModel::IsAffine): the closed loop is
  /// then affine between events and SimulatorOptions::method = affine applies.
  virtual bool IsAffine() const { return false; }

  /// True for the laws (12) whose P, K_p, K_d must satisfy Theorem 2's conditions (P = Pᵀ ≻ 0
  /// and the LMI (13)); the applications check them before running such a law.
  virtual bool RequiresTheoremTwo() const { return false; }

  /// The law's Lyapunov function in `mode` (Theorem 2's V, monitored along runs), or NaN when
  /// it has none (PD).
  virtual double Lyapunov(const LawInput& /*in*/, int /*mode*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }

  /// Convenience: the mode at `in`, zero-valued switching functions counting as positive.
  int SelectMode(const LawInput& in) const;
};

}  // namespace hytrack
