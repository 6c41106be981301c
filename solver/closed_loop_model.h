#pragma once

/// @file
/// The closed loop (7) on one segment of a hybrid run: the extended system's right-hand side
/// F_ε with the segment's frozen pieces, mode and phase, on the integrator's raw state.

#include <string>
#include <vector>

#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/reference_flow.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

/// "t = …, r = (…), x = (…)" for messages.
std::string DescribeState(double t, const State& r, const State& x);

/// What is frozen on a segment. HybridSimulator sets it between segments; the model reads it.
struct SegmentPhase {
  int mode = 0;                ///< the law's mode (while sliding: the mode on the side s > 0)
  bool stuck = false;          ///< the plant rests on the constraint, λ of (2) holds it
  SlidingSurface sliding;      ///< the sliding motion the segment follows, if any
  int force_piece = 0;         ///< Force::Piece of the force
  int feedforward_piece = 0;   ///< and of the feedforward
  int reference_interval = 0;  ///< closed-form reference: the interval (15) is evaluated on
  std::vector<int> signs;      ///< the switching functions' signs (±1)
  std::vector<char> watched;   ///< which of them can end the mode (TrackingController::Watches)
  /// Sampled-data implementation (ImplementationOptions::sampled()): u is the held input, the
  /// mode changes only at updates, and no switching function is watched.
  bool sampled = false;
  double held_input = 0.0;     ///< the zero-order hold's u [m/s^2] (0 before the first update)
  /// The impacts so far, for laws whose mode follows them (ModelTerms::history).
  ImpactHistory history;
};

class ClosedLoopModel {
 public:
  ClosedLoopModel(const HybridProblem& problem, const SimulatorOptions& options);

  /// The integrator's state: q = (r1, r2, x1, x2) with an integrated reference, else x.
  int Size() const { return integrated_ ? 4 : 2; }
  bool integrated() const { return integrated_; }
  bool smooth() const { return smooth_; }
  int NumSwitching() const { return num_switching_; }
  const TrackingController& controller() const { return controller_; }
  SegmentPhase& phase() { return phase_; }
  const SegmentPhase& phase() const { return phase_; }

  /// r and x from the integrator's state (with a reference flow set, r is that flow at t).
  void Unpack(double t, const double* y, State* r, State* x) const;
  void Pack(const State& r, const State& x, double* y) const;
  /// f(t, r), f(t, x), u_ff(t) with the frozen pieces.
  ModelTerms Terms(double t, const State& r, const State& x) const;
  /// u in the segment's phase: the held input when sampled; else the frozen mode's law,
  /// Filippov's equivalent control while sliding, or the blend of SwitchingRule::kSmooth; all
  /// saturated at ±u_max.
  double Control(double t, const State& r, const State& x, const ModelTerms& m) const;
  /// The same before saturation, what the continuous law asks for (not when sampled).
  double RequestedControl(double t, const State& r, const State& x, const ModelTerms& m) const;
  /// u clamped to [−u_max, u_max] (ImplementationOptions::u_max).
  double Saturate(double u) const { return u > u_max_ ? u_max_ : (u < -u_max_ ? -u_max_ : u); }
  /// F_ε of (7) in the segment's phase (the plant frozen while stuck).
  void Derivatives(double t, const State& r, const State& x, State* dr, State* dx) const;
  /// The same with the law in mode `mode` (no sliding, no blend).
  void ModeDerivatives(double t, const State& r, const State& x, int mode, State* dr,
                       State* dx) const;
  /// ṡ_i along the fields of m₊ and m₋, and their controls; false when the law gives no
  /// SwitchingRates.
  bool RatesAcross(double t, const State& r, const State& x, int i, int mode_positive,
                   int mode_negative, SurfaceRates* rates, double* u_positive = nullptr,
                   double* u_negative = nullptr, const ModelTerms* terms = nullptr) const;
  /// The rates across the surface of the phase's sliding motion.
  SurfaceRates SlidingRates(double t, const State& r, const State& x) const;
  /// The law's switching functions; the result stays valid until the next call.
  const std::vector<double>& SwitchingFunctions(double t, const State& r, const State& x) const;

  /// ẏ = F(t, y) on raw arrays: 0, or −1 with the reason in error().
  int RightHandSide(double t, const double* y, double* ydot) const;
  /// While set (not null), the integrated reference r is read from `flow` instead of the
  /// integrator's state: the sliding segments method affine leaves to CVODE (ReferenceFlow).
  void set_reference_flow(const ReferenceFlow* flow) { reference_flow_ = flow; }
  /// Baumgarte's k of the sliding weight (SimulatorOptions::sliding_stabilization).
  double sliding_stabilization() const { return sliding_stabilization_; }

  /// The last failure of the model (a throw, a NaN), or "".
  const std::string& error() const { return error_; }
  void set_error(const std::string& error) const { error_ = error; }

 private:
  double SmoothControl(double t, const State& r, const State& x, const ModelTerms& m) const;

  const Force& force_;
  const Force* feedforward_;
  const ReferenceTrajectory* closed_form_;
  const TrackingController& controller_;
  const bool integrated_;
  const bool smooth_;
  const int num_switching_;
  const double smoothing_width_;
  const double sliding_stabilization_;
  const double u_max_;
  SegmentPhase phase_;
  const ReferenceFlow* reference_flow_ = nullptr;
  mutable std::vector<double> s_, s_dot_;
  mutable std::vector<int> smooth_signs_;
  mutable std::string error_;
};

}  // namespace hytrack
