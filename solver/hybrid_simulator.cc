#include "hytrack/solver/hybrid_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/missed_root_search.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/sliding_motion.h"
#include "hytrack/solver/sundials_handles.h"

namespace hytrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// SwitchingRule::kSmooth blends 2^n modes; more switching functions than this are refused.
constexpr int kMaxSmoothSwitching = 12;

// Times closer than this are the same event time: rounding of breakpoints computed as k·T + a.
// Kept at a few dozen ulp so that merging a root with a nearby stop time never re-phases the
// solution (a wider window would, e.g., snap the integrated reference back onto (14)'s period
// and hide its phase drift).
double Coincidence(double t) {
  return 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
}

std::string Where(double t, const State& r, const State& x) {
  std::ostringstream s;
  s.precision(12);
  s << "t = " << t << ", r = (" << r(0) << ", " << r(1) << "), x = (" << x(0) << ", " << x(1)
    << ")";
  return s.str();
}

// One run of the simulator: owns the segment integrators and the hybrid state between segments.
//
// The loop (Run) steps the segment's integrator. Each return is one of
//  - a step: record the grid up to it and go on;
//  - a root (HandleRoots): an impact (ApplyImpacts), a lift-off, a switching root (a mode
//    switch, or the start of a sliding motion: EnterSliding), the end of a sliding motion, or an
//    extremum of a root function, where a root a step-end check missed is looked for
//    (CertifyExtremum);
//  - a stop time (HandleStop): a breakpoint, a closed-form reference impact, t_end;
// and every event but a plain extremum starts a new segment (BeginSegment), in which the mode,
// the pieces and the phase (free, stuck, sliding) are frozen.
class SimulationRun {
 public:
  SimulationRun(const HybridProblem& problem, const SimulatorOptions& options)
      : problem_(problem),
        options_(options),
        plant_(*problem.plant),
        force_(plant_.force()),
        feedforward_(problem.feedforward.get()),
        controller_(*problem.controller),
        closed_form_(problem.closed_form_reference.get()),
        integrated_(problem.reference_source == ReferenceSource::kIntegrated),
        smooth_(options.switching == SwitchingRule::kSmooth),
        n_(integrated_ ? 4 : 2),
        num_switching_(controller_.NumSwitchingFunctions()),
        layout_(num_switching_),
        s_(num_switching_),
        s_dot_(num_switching_),
        signs_(num_switching_, 1),
        watched_(num_switching_, 1),
        roots_found_(layout_.Size()),
        g_(layout_.Size()),
        g_before_(layout_.Size()) {}

  SimulationResult Run();

  // SegmentSystem callbacks.
  static int RightHandSide(double t, const double* y, double* ydot, void* data);
  static int RootFunctions(double t, const double* y, double* g, void* data);

 private:
  // Model evaluation with the segment's frozen pieces, mode and phase.
  void Unpack(double t, const double* y, State* r, State* x) const;
  void Pack(const State& r, const State& x, double* y) const;
  ModelTerms Terms(double t, const State& r, const State& x) const;
  // u in the current phase: the frozen mode's law, Filippov's equivalent control while sliding,
  // or the blend of SwitchingRule::kSmooth.
  double ControlInput(double t, const State& r, const State& x, const ModelTerms& m) const;
  double SmoothControl(double t, const State& r, const State& x, const ModelTerms& m) const;
  // F_ε of (7) in mode `mode`, with the plant frozen while it is stuck (λ = −(f + u) cancels
  // the acceleration).
  void Derivatives(double t, const State& r, const State& x, int mode, State* dr,
                   State* dx) const;
  // ṡ_i along the fields of m₊ and m₋ (false when the law gives no SwitchingRates).
  bool RatesAcross(double t, const State& r, const State& x, int i, int mode_positive,
                   int mode_negative, SurfaceRates* rates, double* u_positive = nullptr,
                   double* u_negative = nullptr) const;
  void EvaluateRoots(double t, const double* y, double* g);
  bool Used(int slot) const;
  double FiniteDifferenceRate(int slot, double t, const double* y, const double* dy);
  double Primary(int slot, double t, const double* y);

  // Segments.
  void CreateIntegrators();
  SegmentIntegrator* SlidingIntegrator();
  void BeginSegment(const std::vector<int>* forced_signs = nullptr);
  void FreezePieces();
  int SelectMode(double t, const State& r, const State& x, double segment_end,
                 std::vector<int>* signs) const;
  void UpdateWatched();
  double NextStopTime() const;

  // Events.
  void HandleRoots(double t);
  bool CertifyExtremum(double t, double* t_root);
  void HandleSwitchingRoots();
  void HandleStop(double t);
  void ProcessStopAt(double t);
  void ApplyImpacts(bool reference, bool plant);
  void EnterSticking(double start_time);
  bool AccumulationCriterion(double post_speed, double acceleration) const;
  void EnterSliding(int i, int mode_positive, int mode_negative, const SurfaceRates& rates);
  void EndSliding(const char* reason, const SurfaceRates& rates);
  SurfaceRates CurrentSlidingRates() const;
  bool CountSwitch();
  void CheckEventLimit();

  // Recording.
  void SampleGridUpTo(double t);
  void Record(double t, const State& r, const State& x, int mode, SampleKind kind);
  void LogEvent(EventKind kind, EventCopy copy, const State& r_pre, const State& x_pre,
                int mode_before, double value, const SlidingInfo* sliding = nullptr);
  void Fail(SimulationStatus status, const std::string& message);

  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  const Plant& plant_;
  const Force& force_;
  const Force* feedforward_;
  const TrackingController& controller_;
  const ReferenceTrajectory* closed_form_;
  const bool integrated_;
  const bool smooth_;
  const int n_;
  const int num_switching_;
  const RootLayout layout_;
  bool has_rates_ = false;  // the law gives SwitchingRates

  SegmentSystem system_;
  std::unique_ptr<SegmentIntegrator> flow_integrator_;     // the method's integrator
  std::unique_ptr<SegmentIntegrator> sliding_integrator_;  // CVODE Adams for sliding, affine only
  SegmentIntegrator* integrator_ = nullptr;                // the current segment's
  double y_[4] = {0.0, 0.0, 0.0, 0.0};  // the integrator's state: (r, x) or x

  // Hybrid state at the current event time; inside a segment the continuous state is in y_.
  double t_ = 0.0;
  double last_return_ = 0.0;  // the integrator's previous return in this segment
  State r_ = State::Zero();
  State x_ = State::Zero();
  int j_r_ = 0;
  int j_x_ = 0;
  int reference_interval_offset_ = 0;  // closed-form interval index at t0
  bool stuck_ = false;
  SlidingSurface sliding_;
  int mode_ = 0;
  int force_piece_ = 0;
  int feedforward_piece_ = 0;
  double stop_time_ = kInf;  // the current segment's stop time; +inf when none is pending
  mutable std::vector<double> s_;
  mutable std::vector<double> s_dot_;
  std::vector<double> rates_;
  std::vector<int> signs_;
  std::vector<char> watched_;
  std::vector<int> roots_found_;
  std::vector<double> g_, g_before_;

  long segments_ = 0;
  long steps_ = 0;
  long events_ = 0;
  double chatter_window_start_ = -kInf;
  int chatter_count_ = 0;
  long next_grid_ = 0;
  bool done_ = false;
  std::string model_error_;
  SimulationResult result_;
};

// ---------------------------------------------------------------------------------------------
// Model evaluation

void SimulationRun::Unpack(double t, const double* y, State* r, State* x) const {
  if (integrated_) {
    *r = State(y[0], y[1]);
    *x = State(y[2], y[3]);
  } else {
    *r = closed_form_->Evaluate(t, j_r_ + reference_interval_offset_);
    *x = State(y[0], y[1]);
  }
}

void SimulationRun::Pack(const State& r, const State& x, double* y) const {
  if (integrated_) {
    y[0] = r(0);
    y[1] = r(1);
    y[2] = x(0);
    y[3] = x(1);
  } else {
    y[0] = x(0);
    y[1] = x(1);
  }
}

ModelTerms SimulationRun::Terms(double t, const State& r, const State& x) const {
  ModelTerms m;
  m.f_r = force_.Value(t, r(0), r(1), force_piece_);
  m.f_x = force_.Value(t, x(0), x(1), force_piece_);
  m.u_ff = feedforward_ != nullptr ? feedforward_->Value(t, 0.0, 0.0, feedforward_piece_) : 0.0;
  return m;
}

double SimulationRun::SmoothControl(double t, const State& r, const State& x,
                                    const ModelTerms& m) const {
  // Σ over the sign patterns σ of Π_i w_i(σ_i) · u(ModeFromSigns(σ)), with
  // w_i(+) = ½(1 + tanh(s_i/δ)) and w_i(−) = 1 − w_i(+): the law of SwitchingRule::kSmooth.
  controller_.SwitchingFunctions(t, r, x, s_.data());
  std::vector<int> signs(num_switching_);
  double u = 0.0;
  for (unsigned pattern = 0; pattern < (1u << num_switching_); ++pattern) {
    double weight = 1.0;
    for (int i = 0; i < num_switching_; ++i) {
      signs[i] = (pattern >> i) & 1u ? -1 : 1;
      const double positive = 0.5 * (1.0 + std::tanh(s_[i] / options_.smoothing_width));
      weight *= signs[i] > 0 ? positive : 1.0 - positive;
    }
    if (weight == 0.0) continue;
    u += weight * controller_.Control(t, r, x, m, controller_.ModeFromSigns(signs.data()));
  }
  return u;
}

double SimulationRun::ControlInput(double t, const State& r, const State& x,
                                   const ModelTerms& m) const {
  if (smooth_ && num_switching_ > 0) return SmoothControl(t, r, x, m);
  if (!sliding_.active()) return controller_.Control(t, r, x, m, mode_);
  SurfaceRates rates;
  double u_positive = 0.0, u_negative = 0.0;
  RatesAcross(t, r, x, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates,
              &u_positive, &u_negative);
  controller_.SwitchingFunctions(t, r, x, s_.data());
  const double alpha =
      SlidingWeight(s_[sliding_.function], rates, options_.sliding_stabilization);
  return alpha * u_positive + (1.0 - alpha) * u_negative;  // Utkin's equivalent control
}

void SimulationRun::Derivatives(double t, const State& r, const State& x, int mode, State* dr,
                                State* dx) const {
  const ModelTerms m = Terms(t, r, x);
  *dr = State(r(1), m.f_r + m.u_ff);
  const double u = mode == mode_ ? ControlInput(t, r, x, m) : controller_.Control(t, r, x, m, mode);
  *dx = stuck_ ? State(0.0, 0.0) : State(x(1), m.f_x + u);
}

bool SimulationRun::RatesAcross(double t, const State& r, const State& x, int i,
                                int mode_positive, int mode_negative, SurfaceRates* rates,
                                double* u_positive, double* u_negative) const {
  const ModelTerms m = Terms(t, r, x);
  const State dr(r(1), m.f_r + m.u_ff);
  const double up = controller_.Control(t, r, x, m, mode_positive);
  const double un = controller_.Control(t, r, x, m, mode_negative);
  if (u_positive != nullptr) *u_positive = up;
  if (u_negative != nullptr) *u_negative = un;
  const State dxp = stuck_ ? State(0.0, 0.0) : State(x(1), m.f_x + up);
  const State dxn = stuck_ ? State(0.0, 0.0) : State(x(1), m.f_x + un);
  if (!controller_.SwitchingRates(t, r, x, dr, dxp, s_dot_.data())) return false;
  rates->positive = s_dot_[i];
  controller_.SwitchingRates(t, r, x, dr, dxn, s_dot_.data());
  rates->negative = s_dot_[i];
  return true;
}

int SimulationRun::RightHandSide(double t, const double* q, double* dq, void* data) {
  auto* run = static_cast<SimulationRun*>(data);
  try {
    State r, x, dr, dx;
    run->Unpack(t, q, &r, &x);
    run->Derivatives(t, r, x, run->mode_, &dr, &dx);
    if (!dr.allFinite() || !dx.allFinite()) {
      run->model_error_ = "the right-hand side is not finite at " + Where(t, r, x);
      return -1;
    }
    if (run->integrated_) {
      dq[0] = dr(0);
      dq[1] = dr(1);
      dq[2] = dx(0);
      dq[3] = dx(1);
    } else {
      dq[0] = dx(0);
      dq[1] = dx(1);
    }
    return 0;
  } catch (const std::exception& e) {
    run->model_error_ = std::string("the model threw in the right-hand side: ") + e.what();
    return -1;
  }
}

// Whether a primary is a root function of the current segment (the others are held at 1).
bool SimulationRun::Used(int slot) const {
  if (slot == RootLayout::kReference) return integrated_;
  if (slot == RootLayout::kPlant) return !stuck_;
  if (slot == RootLayout::kLiftOff) return stuck_;
  if (slot >= layout_.ExitPositive()) return sliding_.active();
  const int i = slot - RootLayout::kFirstSwitch;
  return !smooth_ && watched_[i] && sliding_.function != i;
}

// The primary root function in `slot` at (t, y), as EvaluateRoots computes it, alone: the
// finite-difference companions evaluate it twice per root check.
double SimulationRun::Primary(int slot, double t, const double* y) {
  if (slot < RootLayout::kFirstSwitch || slot >= layout_.ExitPositive()) {
    State r, x;
    Unpack(t, y, &r, &x);
    if (slot == RootLayout::kReference) return r(0);
    if (slot == RootLayout::kPlant) return x(0);
    if (slot == RootLayout::kLiftOff) {
      const ModelTerms m = Terms(t, r, x);
      return m.f_x + ControlInput(t, r, x, m);
    }
    SurfaceRates rates;
    RatesAcross(t, r, x, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates);
    return slot == layout_.ExitPositive() ? -rates.positive : rates.negative;
  }
  std::vector<double> g(layout_.Size());
  EvaluateRoots(t, y, g.data());
  return g[slot];
}

// ġ by a central difference along the segment's field dy: for the primaries whose rate has no
// closed form here (lift-off, the sliding exits, switching functions of a law without
// SwitchingRates). Its rounding noise, ~ε·|g|/h, only moves where an extremum is reported.
double SimulationRun::FiniteDifferenceRate(int slot, double t, const double* y, const double* dy) {
  const double h = 6e-6 * std::max(1.0, std::abs(t));
  double yp[4], ym[4];
  for (int k = 0; k < n_; ++k) {
    yp[k] = y[k] + h * dy[k];
    ym[k] = y[k] - h * dy[k];
  }
  return (Primary(slot, t + h, yp) - Primary(slot, t - h, ym)) / (2.0 * h);
}

// The segment's event set (RootLayout): primaries, and with certify_roots their companions.
void SimulationRun::EvaluateRoots(double t, const double* q, double* g) {
  State r, x;
  Unpack(t, q, &r, &x);
  std::fill(g, g + layout_.Size(), 1.0);
  if (integrated_) g[RootLayout::kReference] = r(0);
  if (!stuck_) g[RootLayout::kPlant] = x(0);
  if (stuck_) {
    const ModelTerms m = Terms(t, r, x);
    g[RootLayout::kLiftOff] = m.f_x + ControlInput(t, r, x, m);
  }
  if (num_switching_ > 0 && !smooth_) {
    controller_.SwitchingFunctions(t, r, x, s_.data());
    // A switching function exactly at zero reports the segment's sign as ±DBL_MIN instead.
    // Integrators treat a root function that is zero where a segment starts as inactive until
    // it leaves zero, so after a switch reported at s_i = 0 exactly a crossing straight back
    // would go unseen and the run would continue in a mode that contradicts the sign of s_i.
    for (int i = 0; i < num_switching_; ++i) {
      if (!watched_[i] || sliding_.function == i) continue;
      const double s = s_[i];
      g[layout_.Switch(i)] = s == 0.0 ? signs_[i] * std::numeric_limits<double>::min() : s;
    }
  }
  if (sliding_.active()) {
    SurfaceRates rates;
    RatesAcross(t, r, x, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates);
    g[layout_.ExitPositive()] = -rates.positive;  // 0 at α = 1
    g[layout_.ExitNegative()] = rates.negative;   // 0 at α = 0
  }
}

int SimulationRun::RootFunctions(double t, const double* q, double* g, void* data) {
  auto* run = static_cast<SimulationRun*>(data);
  try {
    run->EvaluateRoots(t, q, g);
    const RootLayout& L = run->layout_;
    bool wanted = false;  // companions the integrator uses (it may decide some rigorously)
    if (run->options_.certify_roots) {
      for (int slot = 0; slot < L.NumPrimaries() && !wanted; ++slot) {
        wanted = run->Used(slot) && !run->integrator_->Ignores(L.Companion(slot));
      }
    }
    if (wanted) {
      // The companions: ġ along the segment's field (exact for r1, x1 and a law's s_i).
      State r, x, dr, dx;
      run->Unpack(t, q, &r, &x);
      run->Derivatives(t, r, x, run->mode_, &dr, &dx);
      if (run->integrated_) g[L.Companion(RootLayout::kReference)] = r(1);
      if (!run->stuck_) g[L.Companion(RootLayout::kPlant)] = x(1);
      double dq[4];
      run->Pack(dr, dx, dq);
      bool have_rates = false;
      if (run->num_switching_ > 0 && !run->smooth_) {
        have_rates = run->controller_.SwitchingRates(t, r, x, dr, dx, run->s_dot_.data());
      }
      std::vector<double>& rates = run->rates_;  // s_dot_ is reused by the finite differences
      rates = run->s_dot_;
      for (int slot = RootLayout::kLiftOff; slot < L.NumPrimaries(); ++slot) {
        if (!run->Used(slot) || run->integrator_->Ignores(L.Companion(slot))) continue;
        const bool is_switch = slot >= RootLayout::kFirstSwitch && slot < L.ExitPositive();
        g[L.Companion(slot)] = is_switch && have_rates
                                   ? rates[slot - RootLayout::kFirstSwitch]
                                   : run->FiniteDifferenceRate(slot, t, q, dq);
      }
      // A companion that is exactly zero (a rate below rounding, e.g. the finite difference
      // over a flat stretch) reports +DBL_MIN: a root function that stays exactly zero at and
      // just after a root return is an error for CVODE (cvRcheck2), and ±DBL_MIN is lost in any
      // nonzero value.
      for (int slot = 0; slot < L.NumPrimaries(); ++slot) {
        double& c = g[L.Companion(slot)];
        if (c == 0.0) c = std::numeric_limits<double>::min();
      }
    }
    for (int i = 0; i < run->layout_.Size(); ++i) {
      if (!std::isfinite(g[i])) {
        State r, x;
        run->Unpack(t, q, &r, &x);
        run->model_error_ = "a root function is not finite at " + Where(t, r, x);
        return -1;
      }
    }
    return 0;
  } catch (const std::exception& e) {
    run->model_error_ = std::string("the model threw in a root function: ") + e.what();
    return -1;
  }
}

// ---------------------------------------------------------------------------------------------
// Integrators and segments

void SimulationRun::CreateIntegrators() {
  system_.size = n_;
  system_.rhs = &SimulationRun::RightHandSide;
  system_.roots = &SimulationRun::RootFunctions;
  system_.data = this;
  system_.root_directions.assign(layout_.Size(), 0);
  system_.companion_of.assign(layout_.Size(), -1);
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
    system_.companion_of[layout_.Companion(slot)] = slot;
    system_.root_directions[slot] = layout_.Direction(slot);
    system_.root_directions[layout_.Companion(slot)] = layout_.CompanionDirection(slot);
  }
  Pack(r_, x_, y_);
  if (options_.method == IntegrationMethod::kAffine) {
    flow_integrator_ = std::make_unique<AffineFlowIntegrator>(system_, options_);
  } else {
    flow_integrator_ = std::make_unique<CvodeIntegrator>(system_, options_, t_, y_, problem_.t_end);
  }
  integrator_ = flow_integrator_.get();
}

// Filippov's field is not affine (α is a ratio of the two rates): under method affine, sliding
// segments are integrated by CVODE Adams with the run's tolerances.
SegmentIntegrator* SimulationRun::SlidingIntegrator() {
  if (options_.method != IntegrationMethod::kAffine) return flow_integrator_.get();
  if (!sliding_integrator_) {
    SimulatorOptions adams = options_;
    adams.method = IntegrationMethod::kAdams;
    sliding_integrator_ = std::make_unique<CvodeIntegrator>(system_, adams, t_, y_, problem_.t_end);
  }
  return sliding_integrator_.get();
}

double SimulationRun::NextStopTime() const {
  double stop = std::min(problem_.t_end, force_.NextBreakpoint(t_));
  if (feedforward_ != nullptr) stop = std::min(stop, feedforward_->NextBreakpoint(t_));
  if (!integrated_) stop = std::min(stop, closed_form_->ImpactTime(j_r_ + reference_interval_offset_));
  return stop;
}

int SimulationRun::SelectMode(double t, const State& r, const State& x, double segment_end,
                              std::vector<int>* signs) const {
  if (num_switching_ == 0) return controller_.ModeFromSigns(nullptr);
  controller_.SwitchingFunctions(t, r, x, s_.data());
  bool any_zero = false;
  for (int i = 0; i < num_switching_; ++i) {
    (*signs)[i] = s_[i] >= 0.0 ? 1 : -1;
    any_zero = any_zero || s_[i] == 0.0;
  }
  int mode = controller_.ModeFromSigns(signs->data());
  if (any_zero) {
    // A function exactly at zero takes the sign it has just after t along the flow in the
    // tentative mode; the integrator would not report its crossing (zero roots at t0 are
    // inactive).
    const ModelTerms m = Terms(t, r, x);
    const State dr(r(1), m.f_r + m.u_ff);
    const State dx = stuck_ ? State(0.0, 0.0)
                            : State(x(1), m.f_x + controller_.Control(t, r, x, m, mode));
    const double h = std::min(1e-8 * std::max(1.0, std::abs(t)), 0.5 * (segment_end - t));
    std::vector<double> ahead(num_switching_);
    controller_.SwitchingFunctions(t + h, r + h * dr, x + h * dx, ahead.data());
    for (int i = 0; i < num_switching_; ++i) {
      if (s_[i] == 0.0 && ahead[i] < 0.0) (*signs)[i] = -1;
    }
    mode = controller_.ModeFromSigns(signs->data());
  }
  return mode;
}

void SimulationRun::UpdateWatched() {
  for (int i = 0; i < num_switching_; ++i) watched_[i] = controller_.Watches(i, signs_.data());
}

void SimulationRun::FreezePieces() {
  force_piece_ = force_.Piece(t_, force_.NextBreakpoint(t_));
  if (feedforward_ != nullptr) {
    feedforward_piece_ = feedforward_->Piece(t_, feedforward_->NextBreakpoint(t_));
  }
}

void SimulationRun::BeginSegment(const std::vector<int>* forced_signs) {
  std::vector<int> signs = forced_signs != nullptr ? *forced_signs : signs_;
  bool forced = forced_signs != nullptr;
  // Stops reached by the last return (a root may land on the stop time itself) or coinciding
  // with the current time are processed here, without an integrator step.
  bool stopped = false;
  while (!done_) {
    const double stop = stop_time_ - t_ <= Coincidence(t_) ? stop_time_ : NextStopTime();
    if (stop - t_ > Coincidence(t_)) break;
    t_ = std::max(t_, stop);
    stop_time_ = kInf;  // consumed
    ProcessStopAt(t_);
    forced = false;  // the state may have jumped: select from scratch
    stopped = true;
  }
  if (done_) return;
  stop_time_ = NextStopTime();
  FreezePieces();
  if (sliding_.active() && stopped) {
    // A breakpoint changed the fields: slide on while the surface still attracts, else leave
    // into the side F₊ points to (ṡ₊ ≥ 0: the positive side; so a repelling surface is left
    // into the positive side, where (12) puts its ties).
    const SurfaceRates rates = CurrentSlidingRates();
    if (ClassifySurface(rates) != SurfaceKind::kAttractive) {
      const int i = sliding_.function;
      EndSliding("breakpoint", rates);
      SelectMode(t_, r_, x_, stop_time_, &signs);
      signs[i] = rates.positive >= 0.0 ? 1 : -1;
      forced = true;
    }
  }
  if (forced) {
    signs_ = signs;
    mode_ = controller_.ModeFromSigns(num_switching_ > 0 ? signs_.data() : nullptr);
  } else if (!sliding_.active()) {
    mode_ = SelectMode(t_, r_, x_, stop_time_, &signs_);
  }
  UpdateWatched();

  // Every segment restarts the integrator: the state may have jumped and the right-hand side
  // changed.
  integrator_ = sliding_.active() ? SlidingIntegrator() : flow_integrator_.get();
  Pack(r_, x_, y_);
  integrator_->Restart(t_, y_, stop_time_);
  last_return_ = t_;
  if (segments_++ > 0) ++result_.stats.restarts;
}

// ---------------------------------------------------------------------------------------------
// Events

bool SimulationRun::AccumulationCriterion(double post_speed, double acceleration) const {
  return acceleration < 0.0 &&
         post_speed * post_speed <= 2.0 * (-acceleration) * options_.zeno_height;
}

// An extremum of a root function (a companion's root) at t: if the function has crossed zero
// since the integrator's previous return, a step-end sign check missed the crossing. The
// earliest such root is located on the dense output and reported as if the integrator had
// found it: roots_found_ and y_ then describe it, *t_root is its time. False when nothing was
// missed. A root return that flags no function at all (CVODE 6.4 does this when a crossing it
// located ends a hair past zero) has every primary checked the same way.
bool SimulationRun::CertifyExtremum(double t, double* t_root) {
  EvaluateRoots(t, y_, g_.data());
  double y_before[4];
  if (!integrator_->Dense(last_return_, y_before)) return false;
  EvaluateRoots(last_return_, y_before, g_before_.data());
  const bool any = std::any_of(roots_found_.begin(), roots_found_.end(), [](int f) { return f != 0; });
  MissedRoot best;
  int best_slot = -1;
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
    if ((any && roots_found_[layout_.Companion(slot)] == 0) || !Used(slot)) continue;
    const double before = g_before_[slot], after = g_[slot];
    const int direction = layout_.Direction(slot);
    const bool down = before > 0.0 && after < 0.0 && direction <= 0;
    const bool up = before < 0.0 && after > 0.0 && direction >= 0;
    if (!down && !up) continue;
    MissedRoot root;
    const RootFunction g = [this, slot](double tt, const double* y) { return Primary(slot, tt, y); };
    if (!LocateMissedRoot(*integrator_, n_, g, last_return_, before, t, after, &root)) continue;
    if (best_slot < 0 || root.t < best.t) {
      best = root;
      best_slot = slot;
    }
  }
  if (best_slot < 0) return false;
  std::fill(roots_found_.begin(), roots_found_.end(), 0);
  roots_found_[best_slot] = g_before_[best_slot] > 0.0 ? -1 : 1;
  std::copy(best.y, best.y + n_, y_);
  *t_root = best.t;
  ++result_.stats.certified_roots;
  return true;
}

void SimulationRun::HandleRoots(double t) {
  integrator_->RootsFound(roots_found_.data());
  bool primary = false;
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) primary = primary || roots_found_[slot] != 0;
  if (!primary && !CertifyExtremum(t, &t)) {
    SampleGridUpTo(t);  // an extremum that stayed on its side: the segment goes on
    t_ = last_return_ = t;
    return;
  }
  SampleGridUpTo(t);  // the grid up to the event, from the step's dense output
  t_ = t;
  Unpack(t_, y_, &r_, &x_);
  const bool reference_impact = integrated_ && roots_found_[RootLayout::kReference] < 0;
  const bool plant_impact = !stuck_ && roots_found_[RootLayout::kPlant] < 0;
  const bool lift_off = stuck_ && roots_found_[RootLayout::kLiftOff] > 0;

  if (reference_impact || plant_impact) {
    ApplyImpacts(reference_impact, plant_impact);  // ends a sliding motion first
    if (!done_) BeginSegment();
    return;
  }
  if (lift_off) {
    stuck_ = false;
    LogEvent(EventKind::kLiftOff, EventCopy::kPlant, r_, x_, mode_, t_);
    BeginSegment();
    return;
  }
  if (sliding_.active()) {
    const bool leave_positive = roots_found_[layout_.ExitPositive()] < 0;
    const bool leave_negative = roots_found_[layout_.ExitNegative()] < 0;
    if (leave_positive || leave_negative) {
      // α reached 1 (F₊ turns away from the surface) or 0 (F₋ does): leave into that side.
      const int i = sliding_.function;
      EndSliding(leave_positive ? "alpha = 1" : "alpha = 0", CurrentSlidingRates());
      std::vector<int> signs = signs_;
      signs[i] = leave_positive ? 1 : -1;
      if (CountSwitch()) BeginSegment(&signs);
      return;
    }
  }
  HandleSwitchingRoots();
}

void SimulationRun::HandleSwitchingRoots() {
  if (num_switching_ == 0) return;
  bool fired = false;
  std::vector<int> signs = signs_;
  controller_.SwitchingFunctions(t_, r_, x_, s_.data());
  for (int i = 0; i < num_switching_; ++i) {
    const int found = roots_found_[layout_.Switch(i)];
    if (found != 0) {
      signs[i] = found > 0 ? 1 : -1;  // the sign it crossed to
      fired = true;
    } else if (sliding_.function != i) {
      signs[i] = s_[i] >= 0.0 ? 1 : -1;
    }
  }
  if (!fired) return;  // nothing this run watches changed: continue the same segment
  if (sliding_.active()) {
    // Another switching function changed the law's partition (law (12): the sign of r2 selects
    // the watched surface): the motion ends, s_i taking the side F₊ points to.
    const int i = sliding_.function;
    const SurfaceRates rates = CurrentSlidingRates();
    EndSliding("partition", rates);
    signs[i] = rates.positive >= 0.0 ? 1 : -1;
    if (CountSwitch()) BeginSegment(&signs);
    return;
  }
  // A sliding motion? Both fields across the surface that fired point into it. Not while the
  // plant is stuck: it does not move, both fields give the same ṡ_i, and u acts only through
  // the lift-off condition, so the mode simply switches.
  if (!stuck_) {
    for (int i = 0; i < num_switching_; ++i) {
      if (roots_found_[layout_.Switch(i)] == 0) continue;
      std::vector<int> plus = signs, minus = signs;
      plus[i] = 1;
      minus[i] = -1;
      const int mode_positive = controller_.ModeFromSigns(plus.data());
      const int mode_negative = controller_.ModeFromSigns(minus.data());
      SurfaceRates rates;
      if (mode_positive == mode_negative ||
          !RatesAcross(t_, r_, x_, i, mode_positive, mode_negative, &rates) ||
          ClassifySurface(rates) != SurfaceKind::kAttractive) {
        continue;
      }
      if (options_.switching == SwitchingRule::kStop) {
        std::ostringstream m;
        m << "a sliding motion begins on the switching surface s_" << i << " = 0 between modes "
          << controller_.ModeName(mode_positive) << " and " << controller_.ModeName(mode_negative)
          << " (ds/dt = " << rates.positive << " in " << controller_.ModeName(mode_positive)
          << ", " << rates.negative << " in " << controller_.ModeName(mode_negative) << ") at "
          << Where(t_, r_, x_) << "; solver.switching = stop ends the run here";
        Fail(SimulationStatus::kChattering, m.str());
        return;
      }
      signs_ = plus;
      EnterSliding(i, mode_positive, mode_negative, rates);
      return;
    }
  }
  const int new_mode = controller_.ModeFromSigns(signs.data());
  if (new_mode == mode_) {
    signs_ = signs;
    std::vector<char> before = watched_;
    UpdateWatched();
    if (before == watched_) return;  // same mode and same watched set: no restart needed
    BeginSegment(&signs);
    return;
  }
  const int old_mode = mode_;
  mode_ = new_mode;
  LogEvent(EventKind::kModeSwitch, EventCopy::kNone, r_, x_, old_mode, 0.0);
  ++events_;
  if (!CountSwitch()) return;
  CheckEventLimit();
  if (!done_) BeginSegment(&signs);
}

// Counts a mode switch or a sliding entry or exit towards the chattering limit: more than
// chattering_switches within chattering_window ends the run. False when it did.
bool SimulationRun::CountSwitch() {
  if (t_ - chatter_window_start_ > options_.chattering_window) {
    chatter_window_start_ = t_;
    chatter_count_ = 0;
  }
  if (++chatter_count_ <= options_.chattering_switches) return true;
  std::ostringstream m;
  m << "chattering: more than " << options_.chattering_switches << " mode switches within "
    << options_.chattering_window << " s, at " << Where(t_, r_, x_);
  if (!has_rates_) {
    m << " (the law " << controller_.Name() << " gives no SwitchingRates, so a sliding motion on "
      << "its switching surfaces cannot be continued)";
  }
  Fail(SimulationStatus::kChattering, m.str());
  return false;
}

SurfaceRates SimulationRun::CurrentSlidingRates() const {
  SurfaceRates rates;
  RatesAcross(t_, r_, x_, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates);
  return rates;
}

namespace {

SlidingInfo MakeSlidingInfo(const SlidingSurface& surface, const SurfaceRates& rates,
                            const char* reason) {
  SlidingInfo info;
  info.function = surface.function;
  info.mode_positive = surface.mode_positive;
  info.mode_negative = surface.mode_negative;
  info.rate_positive = rates.positive;
  info.rate_negative = rates.negative;
  info.alpha = SlidingWeight(0.0, rates, 0.0);
  info.reason = reason;
  return info;
}

}  // namespace

void SimulationRun::EnterSliding(int i, int mode_positive, int mode_negative,
                                 const SurfaceRates& rates) {
  const int mode_before = mode_;
  sliding_ = SlidingSurface{i, mode_positive, mode_negative};
  mode_ = mode_positive;
  const SlidingInfo info = MakeSlidingInfo(sliding_, rates, "");
  LogEvent(EventKind::kSlidingStart, EventCopy::kNone, r_, x_, mode_before, 0.0, &info);
  ++events_;
  if (!CountSwitch()) return;
  CheckEventLimit();
  std::vector<int> signs = signs_;
  signs[i] = 1;
  if (!done_) BeginSegment(&signs);
}

void SimulationRun::EndSliding(const char* reason, const SurfaceRates& rates) {
  const SlidingInfo info = MakeSlidingInfo(sliding_, rates, reason);
  sliding_ = SlidingSurface();
  LogEvent(EventKind::kSlidingEnd, EventCopy::kNone, r_, x_, mode_, 0.0, &info);
}

void SimulationRun::HandleStop(double t) {
  t_ = t;
  Unpack(t_, y_, &r_, &x_);
  BeginSegment();  // processes the stop just reached
}

void SimulationRun::ProcessStopAt(double t) {
  if (t >= problem_.t_end - Coincidence(problem_.t_end)) {
    done_ = true;
    result_.status = SimulationStatus::kReachedEnd;
    return;  // a sliding motion still going on stays open
  }
  if (!integrated_ &&
      std::abs(t - closed_form_->ImpactTime(j_r_ + reference_interval_offset_)) <= Coincidence(t)) {
    ApplyImpacts(true, false);
    if (done_) return;
  }
  const double before = t - 2.0 * Coincidence(t);
  const bool force_break = std::abs(force_.NextBreakpoint(before) - t) <= Coincidence(t);
  const bool ff_break =
      feedforward_ != nullptr && std::abs(feedforward_->NextBreakpoint(before) - t) <= Coincidence(t);
  if (force_break || ff_break) LogEvent(EventKind::kBreakpoint, EventCopy::kNone, r_, x_, mode_, t);
}

void SimulationRun::ApplyImpacts(bool reference, bool plant) {
  const State r_pre = r_;
  const State x_pre = x_;
  const int mode_before = mode_;
  Record(t_, r_, x_, mode_, SampleKind::kPreJump);
  if (sliding_.active()) EndSliding("impact", CurrentSlidingRates());
  const double eps = plant_.restitution();
  if (reference) {
    if (integrated_) {
      r_ = plant_.Jump(State(0.0, r_(1)));  // (6b); r ∈ D means r1 = 0
    } else {
      r_ = closed_form_->Evaluate(t_, j_r_ + 1 + reference_interval_offset_);
    }
    ++j_r_;
    if (integrated_ && closed_form_ != nullptr) {
      const double exact = closed_form_->ImpactTime(j_r_ - 1 + reference_interval_offset_);
      result_.reference_impact_drift =
          std::max(result_.reference_impact_drift, std::abs(t_ - exact));
    }
  }
  if (plant) {
    x_ = plant_.Jump(State(0.0, x_(1)));  // (6c); x ∈ D means x1 = 0
    ++j_x_;
  }
  std::vector<int> signs(num_switching_, 1);
  mode_ = SelectMode(t_, r_, x_, NextStopTime(), &signs);
  Record(t_, r_, x_, mode_, SampleKind::kPostJump);
  const EventCopy copy = reference && plant ? EventCopy::kBoth
                                            : (reference ? EventCopy::kReference : EventCopy::kPlant);
  LogEvent(EventKind::kImpact, copy, r_pre, x_pre, mode_before, 0.0);
  ++events_;

  if (reference) {
    const ModelTerms m = Terms(t_, r_, x_);
    const double a = m.f_r + m.u_ff;
    // r2⁺ = 0 means the reference reached the origin; a tiny bounce under a < 0 means its
    // impacts accumulate. Either contradicts inf |r| > 0 of Assumption 1.
    if (r_(1) <= 0.0 || AccumulationCriterion(r_(1), a)) {
      Fail(SimulationStatus::kReferenceViolatesAssumption1,
           "the reference's impacts accumulate or it reaches the origin (Assumption 1) at " +
               Where(t_, r_, x_));
      return;
    }
  }
  if (plant) {
    const ModelTerms m = Terms(t_, r_, x_);
    const double accel = m.f_x + ControlInput(t_, r_, x_, m);
    if (AccumulationCriterion(x_(1), accel)) {
      const double speed = x_(1);
      const double t_inf = eps < 1.0 ? t_ + 2.0 * speed / (-accel * (1.0 - eps)) : t_;
      LogEvent(EventKind::kZeno, EventCopy::kPlant, r_, x_, mode_, t_inf);
      EnterSticking(t_inf);
    }
  }
  CheckEventLimit();
}

void SimulationRun::EnterSticking(double start_time) {
  const State x_pre = x_;
  x_ = State(0.0, 0.0);
  stuck_ = true;
  LogEvent(EventKind::kStick, EventCopy::kPlant, r_, x_pre, mode_, start_time);
}

void SimulationRun::CheckEventLimit() {
  if (!done_ && events_ > options_.max_events) {
    Fail(SimulationStatus::kEventLimit,
         "more than SimulatorOptions::max_events = " + std::to_string(options_.max_events) +
             " impacts, mode switches and sliding motions, at " + Where(t_, r_, x_));
  }
}

// ---------------------------------------------------------------------------------------------
// Recording

void SimulationRun::Record(double t, const State& r, const State& x, int mode, SampleKind kind) {
  ArcSample s;
  s.t = t;
  s.j_r = j_r_;
  s.j_x = j_x_;
  s.r = r;
  s.x = x;
  s.mode = smooth_ ? controller_.SelectMode(t, r, x) : mode;
  s.sliding_mode = sliding_.active() ? sliding_.mode_negative : -1;
  const ModelTerms m = Terms(t, r, x);
  s.u = mode == mode_ ? ControlInput(t, r, x, m) : controller_.Control(t, r, x, m, mode);
  s.lambda = stuck_ ? std::max(0.0, -(m.f_x + s.u)) : 0.0;  // (2)
  s.kind = kind;
  result_.arc.samples.push_back(s);
}

void SimulationRun::LogEvent(EventKind kind, EventCopy copy, const State& r_pre,
                             const State& x_pre, int mode_before, double value,
                             const SlidingInfo* sliding) {
  HybridEvent e;
  e.t = t_;
  e.kind = kind;
  e.copy = copy;
  e.pre << r_pre, x_pre;
  e.post << r_, x_;
  e.mode_before = mode_before;
  e.mode_after = mode_;
  e.j_r = j_r_;
  e.j_x = j_x_;
  e.value = value;
  if (sliding != nullptr) e.sliding = *sliding;
  result_.arc.events.push_back(e);
}

void SimulationRun::SampleGridUpTo(double t) {
  if (options_.output_dt <= 0.0) return;
  for (;;) {
    const double tg = problem_.t0 + static_cast<double>(next_grid_) * options_.output_dt;
    if (tg > t || tg > problem_.t_end + Coincidence(problem_.t_end)) return;
    State r = r_, x = x_;
    if (integrator_) {
      double y[4];
      if (!integrator_->Dense(tg, y)) {
        throw std::runtime_error("dense output failed at the grid time " + FormatShortest(tg));
      }
      Unpack(tg, y, &r, &x);
    }
    Record(tg, r, x, mode_, SampleKind::kGrid);
    ++next_grid_;
  }
}

void SimulationRun::Fail(SimulationStatus status, const std::string& message) {
  done_ = true;
  result_.status = status;
  result_.message = message;
}

// ---------------------------------------------------------------------------------------------

SimulationResult SimulationRun::Run() {
  const auto start = std::chrono::steady_clock::now();
  t_ = problem_.t0;
  x_ = problem_.x0;
  if (closed_form_ != nullptr) reference_interval_offset_ = closed_form_->IntervalAt(t_);
  r_ = integrated_ ? problem_.r0 : closed_form_->Evaluate(t_, reference_interval_offset_);
  FreezePieces();
  mode_ = SelectMode(t_, r_, x_, NextStopTime(), &signs_);
  try {
    if (num_switching_ > 0) {
      has_rates_ = controller_.SwitchingRates(t_, r_, x_, r_, x_, s_dot_.data());
    }
    if (x_.norm() == 0.0) {  // at rest on the constraint: stuck while f + u ≤ 0 (2)
      const ModelTerms m = Terms(t_, r_, x_);
      if (m.f_x + ControlInput(t_, r_, x_, m) <= 0.0) EnterSticking(t_);
    }
    SampleGridUpTo(t_);  // the grid row at t0 is the initial state, before any jump at t0
    if (options_.output_dt <= 0.0) Record(t_, r_, x_, mode_, SampleKind::kStart);
    CreateIntegrators();
    const bool reference_in_d = integrated_ && r_(0) == 0.0 && r_(1) < 0.0;
    const bool plant_in_d = !stuck_ && x_(0) == 0.0 && x_(1) < 0.0;
    if (integrated_ && r_.norm() == 0.0) {
      Fail(SimulationStatus::kReferenceViolatesAssumption1,
           "the reference starts at the origin (Assumption 1): " + Where(t_, r_, x_));
    } else if (reference_in_d || plant_in_d) {
      ApplyImpacts(reference_in_d, plant_in_d);
    }
    if (!done_) BeginSegment();
    double tret = t_;
    while (!done_) {
      const int flag = integrator_->Step(&tret, y_);
      if (flag < 0) {
        // After a failure the integrator's output is not a solution. The last good point is
        // the last step this loop accepted (t_): a step the integrator took but whose root check
        // failed was never checked for events. Its state is the dense output at t_, which lies
        // in the last step either way; at the start of a segment it is the initial state.
        double y_good[4];
        if (integrator_->Dense(t_, y_good)) Unpack(t_, y_good, &r_, &x_);
        const std::string error = integrator_->LastError();
        const std::string detail = error.empty() ? "" : " [" + error + "]";
        if (!model_error_.empty()) {
          Fail(SimulationStatus::kModelFailure,
               model_error_ + " (" + ToString(options_.method) + ": " + CvodeFlagName(flag) +
                   detail + ")");
        } else {
          Fail(SimulationStatus::kSolverFailure,
               "the " + ToString(options_.method) + " integrator failed with " +
                   CvodeFlagName(flag) + detail + " at " + Where(t_, r_, x_));
        }
        break;
      }
      // A step's grid rows are recorded at once; a root's only up to the event (HandleRoots),
      // which may lie before the return when it was a root the step-end check missed.
      if (flag != kStepRoot) SampleGridUpTo(tret);
      if (!model_error_.empty()) {
        // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
        // would retry with ever smaller steps: a model that threw or gave NaN ends the run.
        t_ = tret;
        Unpack(t_, y_, &r_, &x_);
        Fail(SimulationStatus::kModelFailure, model_error_);
        break;
      }
      if (++steps_ > options_.max_steps) {
        t_ = tret;
        Unpack(t_, y_, &r_, &x_);
        Fail(SimulationStatus::kSolverFailure,
             "CV_TOO_MUCH_WORK: more than SimulatorOptions::max_steps = " +
                 std::to_string(options_.max_steps) + " steps, at " + Where(t_, r_, x_));
        break;
      }
      if (flag == kStepRoot) {
        HandleRoots(tret);
      } else if (flag == kStepStop) {
        HandleStop(tret);
      } else {
        t_ = last_return_ = tret;
      }
    }
  } catch (const SundialsError& e) {
    Fail(SimulationStatus::kSolverFailure, std::string(e.what()) + " at t = " + FormatShortest(t_));
  } catch (const std::exception& e) {
    Fail(SimulationStatus::kModelFailure, std::string("the model threw: ") + e.what());
  }
  if (flow_integrator_) flow_integrator_->AddStatistics(&result_.stats);
  if (sliding_integrator_) sliding_integrator_->AddStatistics(&result_.stats);
  result_.end_time = t_;
  if (result_.arc.samples.empty() || result_.arc.samples.back().t != t_) {
    Record(t_, r_, x_, mode_, SampleKind::kEnd);
  }
  result_.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(result_);
}

}  // namespace

HybridSimulator::HybridSimulator(const SimulatorOptions& options) : options_(options) {
  ThrowIfInvalid(options_);
}

SimulationResult HybridSimulator::Simulate(const HybridProblem& problem) const {
  ThrowIfInvalid(problem);
  std::string error;
  if (!CheckMethodApplies(problem, options_.method, "SimulatorOptions", "method", &error)) {
    throw std::invalid_argument(error);
  }
  const int num_switching = problem.controller->NumSwitchingFunctions();
  if (options_.switching == SwitchingRule::kSmooth && num_switching > kMaxSmoothSwitching) {
    throw std::invalid_argument(
        "SimulatorOptions::switching = smooth. Violated constraint: the law " +
        problem.controller->Name() + " has " + std::to_string(num_switching) +
        " switching functions, at most " + std::to_string(kMaxSmoothSwitching) +
        " can be blended (2^n modes)");
  }
  SimulationRun run(problem, options_);
  return run.Run();
}

}  // namespace hytrack
