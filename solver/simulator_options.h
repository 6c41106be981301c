#pragma once

#include <limits>
#include <string>

namespace hytrack {

/// The integrator of the flow between events.
enum class IntegrationMethod {
  kAdams,   ///< CVODE CV_ADAMS with fixed-point iteration: non-stiff problems (default).
  kBdf,     ///< CVODE CV_BDF with Newton iteration and a dense direct linear solver: stiff.
  /// The exact flow of an affine, time-invariant right-hand side (AffineFlowIntegrator): the
  /// paper's closed loops under constant, spring and damper forces and a piecewise-constant
  /// feedforward, with an integrated reference. Exact to rounding; rtol/atol do not apply.
  kAffine,
};

/// "adams", "bdf" or "affine".
std::string ToString(IntegrationMethod method);
/// Parses "adams", "bdf" or "affine". @throws std::invalid_argument otherwise.
IntegrationMethod ParseIntegrationMethod(const std::string& text);

/// What the simulator does where a switched law meets a switching surface that the fields of
/// both neighbouring modes point into (a sliding motion).
enum class SwitchingRule {
  /// Continue on the surface with Filippov's convex combination of the two fields (Utkin's
  /// equivalent control); needs TrackingController::SwitchingRates (default).
  kFilippov,
  /// End the run there with status chattering, naming the surface (shows where sliding starts).
  kStop,
  /// No switching roots: the modes are blended by the sigmoid ½(1 + tanh(s_i/δ)) of every
  /// switching function, δ = smoothing_width. A regularisation for cross-checking kFilippov
  /// (stiff for small δ: use bdf).
  kSmooth,
};

/// "filippov", "stop" or "smooth".
std::string ToString(SwitchingRule rule);
/// Parses "filippov", "stop" or "smooth". @throws std::invalid_argument otherwise.
SwitchingRule ParseSwitchingRule(const std::string& text);

/// Options of HybridSimulator. Every field has its default here; IsValid() is the one check.
struct SimulatorOptions {
  IntegrationMethod method = IntegrationMethod::kAdams;
  double rtol = 1e-10;  ///< CVODE relative tolerance, > 0
  double atol = 1e-10;  ///< CVODE absolute tolerance for every component, > 0
  /// Largest step CVODE may take [s]; 0 means no limit.
  double max_step = 0.0;
  /// Smallest step CVODE may take [s] (CVodeSetMinStep); 0 means CVODE's default.
  double min_step = 0.0;
  /// Largest number of integrator returns in one run (steps, and returns at extrema of root
  /// functions, see certify_roots), > 0; past it the run ends with kSolverFailure
  /// (CV_TOO_MUCH_WORK). The simulator steps with CV_ONE_STEP, so CVODE's own mxstep never acts.
  /// A total, like HyEQ's JSPAN for jumps: 10^8 lets the paper's example run 10^7 s (about 7
  /// steps per second under Adams) and stops a runaway after a few minutes of work.
  long max_steps = 100000000;
  /// Output grid spacing [s]: samples at t0 + k·output_dt from CVODE's dense output; 0 means
  /// no grid (only the initial point, the rows around jumps and the end point are recorded).
  double output_dt = 0.0;
  /// Grid rows only from this time on [s] (−infinity: from t0). Sweeps use it to keep just the
  /// window that d_eps_ultimate is measured on.
  double output_from = -std::numeric_limits<double>::infinity();
  /// Record u and λ in each row (they cost an evaluation of the law); sweeps, which read only the
  /// states, turn it off and get u = λ = 0 in their rows.
  bool record_inputs = true;
  /// Largest number of impacts plus mode switches in one run, > 0; status kEventLimit past it.
  /// 10^7 lets the paper's example run 1.5·10^7 s (2 events per 3 s); a streamed run keeps no
  /// events, an in-memory one about 150 bytes each.
  long max_events = 10000000;
  /// Accumulation criterion: after an impact, if the acceleration at the constraint a = f + u
  /// points into it (a < 0) and the next bounce would rise no higher than zeno_height
  /// (v⁺²/(2|a|) ≤ zeno_height), the impacts are taken to accumulate [m], > 0. The accumulation
  /// time of the remaining geometric series under constant a, t∞ = t + 2v⁺/(|a|(1 − ε)), is
  /// recorded as the start of sticking. Why not a tiny threshold: CVODE locates an impact to
  /// about atol in position, i.e. to atol/v in time, so ever smaller bounces are ever worse
  /// resolved; extrapolating from a bounce that is still well resolved is more accurate (free
  /// ball: t∞ to ~1e-10 with atol = 1e-12, against 8e-9 when bouncing down to 1e-9 m).
  double zeno_height = 1e-6;
  /// Chattering: more than chattering_switches mode switches within chattering_window of time.
  int chattering_switches = 50;
  double chattering_window = 1e-9;  ///< [s], > 0
  /// Sliding motions on switching surfaces, see SwitchingRule.
  SwitchingRule switching = SwitchingRule::kFilippov;
  /// δ of SwitchingRule::kSmooth, in the units of the switching functions, > 0.
  double smoothing_width = 1e-4;
  /// k [1/s] of the stabilisation ṡ = −k s that keeps a sliding motion on its surface against
  /// integration drift, ≥ 0 (0: ṡ = 0, Filippov's field unchanged).
  double sliding_stabilization = 10.0;
  /// Watch every root function's rate as well (RootLayout), so that a root function that
  /// crosses zero twice inside one integrator step is still found. Off only to measure what a
  /// step-end sign check alone misses, and what watching costs.
  bool certify_roots = true;

  /// False with "SimulatorOptions::field = value. Violated constraint: rule." on failure.
  bool IsValid(std::string* error) const;
};

}  // namespace hytrack
