#include "hytrack/solver/hybrid_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/segment_event_set.h"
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
  SimulationRun(const HybridProblem& problem, const SimulatorOptions& options,
                ArcObserver* observer)
      : problem_(problem),
        observer_(observer),
        options_(options),
        plant_(*problem.plant),
        force_(plant_.force()),
        feedforward_(problem.feedforward.get()),
        controller_(*problem.controller),
        closed_form_(problem.closed_form_reference.get()),
        integrated_(problem.reference_source == ReferenceSource::kIntegrated),
        num_switching_(controller_.NumSwitchingFunctions()),
        model_(problem, options),
        phase_(model_.phase()),
        event_set_(model_, options),
        implementation_(problem.implementation),
        roots_found_(event_set_.layout().Size()),
        rng_(problem.implementation.seed) {}

  SimulationResult Run();

 private:
  // SegmentSystem callbacks: the closed loop (7) and the segment's event set.
  static int RightHandSide(double t, const double* y, double* ydot, void* data);
  static int RootFunctions(double t, const double* y, double* g, void* data);

  // Segments.
  void CreateIntegrators();
  SegmentIntegrator* SlidingIntegrator();
  void BeginSegment(const std::vector<int>* forced_signs = nullptr);
  void FreezePieces();
  int SelectMode(double t, const State& r, const State& x, double segment_end,
                 std::vector<int>* signs) const;
  void UpdateWatched();
  double NextStopTime() const;

  // Events: what ends a segment, and what happens then.
  void HandleRoots(double t);
  void HandleSwitchingRoots();
  void HandleStop(double t);
  void ProcessStopAt(double t);
  void ApplyImpacts(bool reference, bool plant);
  void EnterSticking(double start_time);
  void EnterSliding(int i, int mode_positive, int mode_negative, const SurfaceRates& rates);
  void EndSliding(const char* reason, const SurfaceRates& rates);
  bool CountSwitch();
  void CheckEventLimit();
  // The sampled-data implementation (ImplementationOptions): samples and updates are stop times.
  double NextSampleTime() const;
  void ServeSampleAt(double t);
  void TakeSample();
  void ApplyUpdate();
  void TrackRequestedInput(double t);  // continuous law: |u| asked for, at integrator returns

  // Recording.
  void SampleGridUpTo(double t);
  void Record(double t, const State& r, const State& x, SampleKind kind);
  void LogEvent(EventKind kind, EventCopy copy, const State& r_pre, const State& x_pre,
                int mode_before, double value, const SlidingInfo* sliding = nullptr);
  void Fail(SimulationStatus status, const std::string& message);

  const HybridProblem& problem_;
  ArcObserver* const observer_;  // gets the rows and events instead of result_.arc, or null
  const SimulatorOptions& options_;
  const Plant& plant_;
  const Force& force_;
  const Force* feedforward_;
  const TrackingController& controller_;
  const ReferenceTrajectory* closed_form_;
  const bool integrated_;
  const int num_switching_;
  ClosedLoopModel model_;
  SegmentPhase& phase_;  // the model's: mode, stuck, sliding, pieces, signs, watched
  SegmentEventSet event_set_;
  const ImplementationOptions& implementation_;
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
  double stop_time_ = kInf;  // the current segment's stop time; +inf when none is pending
  std::vector<int> roots_found_;

  long segments_ = 0;
  long steps_ = 0;
  long event_count_ = 0;
  double chatter_window_start_ = -kInf;
  int chatter_count_ = 0;
  long next_grid_ = 0;
  bool recorded_ = false;       // a row has been recorded ...
  double last_recorded_ = 0.0;  // ... at this time
  bool done_ = false;
  SimulationResult result_;

  // Sampled data: the next sample's index, the update waiting for its delay, and the time the
  // held input has been saturated.
  long next_sample_ = 0;
  bool pending_ = false;
  double pending_u_ = 0.0;
  double pending_time_ = 0.0;
  int pending_mode_ = 0;
  bool pending_saturated_ = false;
  double hold_start_ = 0.0;
  bool hold_saturated_ = false;
  double saturated_time_ = 0.0;
  double last_track_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

int SimulationRun::RightHandSide(double t, const double* y, double* ydot, void* data) {
  return static_cast<SimulationRun*>(data)->model_.RightHandSide(t, y, ydot);
}

int SimulationRun::RootFunctions(double t, const double* y, double* g, void* data) {
  return static_cast<SimulationRun*>(data)->event_set_.Evaluate(t, y, g);
}

// ---------------------------------------------------------------------------------------------
// Integrators and segments

void SimulationRun::CreateIntegrators() {
  system_.size = model_.Size();
  system_.rhs = &SimulationRun::RightHandSide;
  system_.roots = &SimulationRun::RootFunctions;
  system_.data = this;
  event_set_.Describe(&system_);
  model_.Pack(r_, x_, y_);
  if (options_.method == IntegrationMethod::kAffine) {
    flow_integrator_ = std::make_unique<AffineFlowIntegrator>(system_, options_);
  } else {
    flow_integrator_ = std::make_unique<CvodeIntegrator>(system_, options_, t_, y_, problem_.t_end);
  }
  integrator_ = flow_integrator_.get();
  event_set_.set_integrator(integrator_);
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
  if (implementation_.sampled()) stop = std::min(stop, NextSampleTime());
  if (pending_) stop = std::min(stop, pending_time_);
  return stop;
}

int SimulationRun::SelectMode(double t, const State& r, const State& x, double segment_end,
                              std::vector<int>* signs) const {
  if (num_switching_ == 0) return controller_.NextMode(nullptr, phase_.mode);
  const std::vector<double>& s = model_.SwitchingFunctions(t, r, x);
  bool any_zero = false;
  for (int i = 0; i < num_switching_; ++i) {
    (*signs)[i] = s[i] >= 0.0 ? 1 : -1;
    any_zero = any_zero || s[i] == 0.0;
  }
  int mode = controller_.NextMode(signs->data(), phase_.mode);
  if (any_zero) {
    // A function exactly at zero takes the sign it has just after t along the flow in the
    // tentative mode; the integrator would not report its crossing (zero roots at t0 are
    // inactive).
    State dr, dx;
    model_.ModeDerivatives(t, r, x, mode, &dr, &dx);
    const double h = std::min(1e-8 * std::max(1.0, std::abs(t)), 0.5 * (segment_end - t));
    std::vector<double> ahead(num_switching_);
    controller_.SwitchingFunctions(t + h, r + h * dr, x + h * dx, ahead.data());
    for (int i = 0; i < num_switching_; ++i) {
      if (s[i] == 0.0 && ahead[i] < 0.0) (*signs)[i] = -1;
    }
    mode = controller_.NextMode(signs->data(), phase_.mode);
  }
  return mode;
}

void SimulationRun::UpdateWatched() {
  for (int i = 0; i < num_switching_; ++i) phase_.watched[i] = controller_.Watches(i, phase_.signs.data());
}

void SimulationRun::FreezePieces() {
  phase_.force_piece = force_.Piece(t_, force_.NextBreakpoint(t_));
  if (feedforward_ != nullptr) {
    phase_.feedforward_piece = feedforward_->Piece(t_, feedforward_->NextBreakpoint(t_));
  }
}

void SimulationRun::BeginSegment(const std::vector<int>* forced_signs) {
  std::vector<int> signs = forced_signs != nullptr ? *forced_signs : phase_.signs;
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
  if (phase_.sliding.active() && stopped) {
    // A breakpoint changed the fields: slide on while the surface still attracts, else leave
    // into the side F₊ points to (ṡ₊ ≥ 0: the positive side; so a repelling surface is left
    // into the positive side, where (12) puts its ties).
    const SurfaceRates rates = model_.SlidingRates(t_, r_, x_);
    if (ClassifySurface(rates) != SurfaceKind::kAttractive) {
      const int i = phase_.sliding.function;
      EndSliding("breakpoint", rates);
      SelectMode(t_, r_, x_, stop_time_, &signs);
      signs[i] = rates.positive >= 0.0 ? 1 : -1;
      forced = true;
    }
  }
  if (forced) {
    phase_.signs = signs;
    phase_.mode = controller_.NextMode(num_switching_ > 0 ? phase_.signs.data() : nullptr, phase_.mode);
  } else if (!phase_.sliding.active() && !phase_.sampled) {
    phase_.mode = SelectMode(t_, r_, x_, stop_time_, &phase_.signs);
  }
  UpdateWatched();

  // Every segment restarts the integrator: the state may have jumped and the right-hand side
  // changed.
  integrator_ = phase_.sliding.active() ? SlidingIntegrator() : flow_integrator_.get();
  event_set_.set_integrator(nullptr);  // the restart sees every companion
  event_set_.Freeze();
  model_.Pack(r_, x_, y_);
  integrator_->Restart(t_, y_, stop_time_);
  event_set_.set_integrator(integrator_);
  event_set_.Freeze();
  last_return_ = t_;
  if (segments_++ > 0) ++result_.stats.restarts;
}

// ---------------------------------------------------------------------------------------------
// Events


void SimulationRun::HandleRoots(double t) {
  integrator_->RootsFound(roots_found_.data());
  bool primary = false;
  for (int slot = 0; slot < event_set_.layout().NumPrimaries(); ++slot) primary = primary || roots_found_[slot] != 0;
  if (!primary) {  // an extremum (a companion's root): did a function cross before it?
    if (!event_set_.CertifyExtremum(*integrator_, last_return_, t, y_, &roots_found_, &t)) {
      SampleGridUpTo(t);  // it stayed on its side: the segment goes on
      t_ = last_return_ = t;
      return;
    }
    ++result_.stats.certified_roots;
  }
  SampleGridUpTo(t);  // the grid up to the event, from the step's dense output
  t_ = t;
  model_.Unpack(t_, y_, &r_, &x_);
  const bool reference_impact = integrated_ && roots_found_[RootLayout::kReference] < 0;
  const bool plant_impact = !phase_.stuck && roots_found_[RootLayout::kPlant] < 0;
  const bool lift_off = phase_.stuck && roots_found_[RootLayout::kLiftOff] > 0;

  if (reference_impact || plant_impact) {
    ApplyImpacts(reference_impact, plant_impact);  // ends a sliding motion first
    if (!done_) BeginSegment();
    return;
  }
  if (lift_off) {
    phase_.stuck = false;
    LogEvent(EventKind::kLiftOff, EventCopy::kPlant, r_, x_, phase_.mode, t_);
    BeginSegment();
    return;
  }
  if (phase_.sliding.active()) {
    const bool leave_positive = roots_found_[event_set_.layout().ExitPositive()] < 0;
    const bool leave_negative = roots_found_[event_set_.layout().ExitNegative()] < 0;
    if (leave_positive || leave_negative) {
      // α reached 1 (F₊ turns away from the surface) or 0 (F₋ does): leave into that side.
      const int i = phase_.sliding.function;
      EndSliding(leave_positive ? "alpha = 1" : "alpha = 0", model_.SlidingRates(t_, r_, x_));
      std::vector<int> signs = phase_.signs;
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
  std::vector<int> signs = phase_.signs;
  const std::vector<double>& s = model_.SwitchingFunctions(t_, r_, x_);
  for (int i = 0; i < num_switching_; ++i) {
    const int found = roots_found_[event_set_.layout().Switch(i)];
    if (found != 0) {
      signs[i] = found > 0 ? 1 : -1;  // the sign it crossed to
      fired = true;
    } else if (phase_.sliding.function != i) {
      signs[i] = s[i] >= 0.0 ? 1 : -1;
    }
  }
  if (!fired) return;  // nothing this run watches changed: continue the same segment
  if (phase_.sliding.active()) {
    // Another switching function changed the law's partition (law (12): the sign of r2 selects
    // the watched surface): the motion ends, s_i taking the side F₊ points to.
    const int i = phase_.sliding.function;
    const SurfaceRates rates = model_.SlidingRates(t_, r_, x_);
    EndSliding("partition", rates);
    signs[i] = rates.positive >= 0.0 ? 1 : -1;
    if (CountSwitch()) BeginSegment(&signs);
    return;
  }
  // A sliding motion? Both fields across the surface that fired point into it. Not while the
  // plant is stuck: it does not move, both fields give the same ṡ_i, and u acts only through
  // the lift-off condition, so the mode simply switches.
  if (!phase_.stuck) {
    for (int i = 0; i < num_switching_; ++i) {
      if (roots_found_[event_set_.layout().Switch(i)] == 0) continue;
      std::vector<int> plus = signs, minus = signs;
      plus[i] = 1;
      minus[i] = -1;
      const int mode_positive = controller_.NextMode(plus.data(), phase_.mode);
      const int mode_negative = controller_.NextMode(minus.data(), phase_.mode);
      SurfaceRates rates;
      if (mode_positive == mode_negative ||
          !model_.RatesAcross(t_, r_, x_, i, mode_positive, mode_negative, &rates) ||
          ClassifySurface(rates) != SurfaceKind::kAttractive) {
        continue;
      }
      if (options_.switching == SwitchingRule::kStop) {
        std::ostringstream m;
        m << "a sliding motion begins on the switching surface s_" << i << " = 0 between modes "
          << controller_.ModeName(mode_positive) << " and " << controller_.ModeName(mode_negative)
          << " (ds/dt = " << rates.positive << " in " << controller_.ModeName(mode_positive)
          << ", " << rates.negative << " in " << controller_.ModeName(mode_negative) << ") at "
          << DescribeState(t_, r_, x_) << "; solver.switching = stop ends the run here";
        Fail(SimulationStatus::kChattering, m.str());
        return;
      }
      phase_.signs = plus;
      EnterSliding(i, mode_positive, mode_negative, rates);
      return;
    }
  }
  const int new_mode = controller_.NextMode(signs.data(), phase_.mode);
  if (new_mode == phase_.mode) {
    phase_.signs = signs;
    std::vector<char> before = phase_.watched;
    UpdateWatched();
    if (before == phase_.watched) return;  // same mode and same watched set: no restart needed
    BeginSegment(&signs);
    return;
  }
  const int old_mode = phase_.mode;
  phase_.mode = new_mode;
  LogEvent(EventKind::kModeSwitch, EventCopy::kNone, r_, x_, old_mode, 0.0);
  ++event_count_;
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
    << options_.chattering_window << " s, at " << DescribeState(t_, r_, x_);
  if (!has_rates_) {
    m << " (the law " << controller_.Name() << " gives no SwitchingRates, so a sliding motion on "
      << "its switching surfaces cannot be continued)";
  }
  Fail(SimulationStatus::kChattering, m.str());
  return false;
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
  const int mode_before = phase_.mode;
  phase_.sliding = SlidingSurface{i, mode_positive, mode_negative};
  phase_.mode = mode_positive;
  const SlidingInfo info = MakeSlidingInfo(phase_.sliding, rates, "");
  LogEvent(EventKind::kSlidingStart, EventCopy::kNone, r_, x_, mode_before, 0.0, &info);
  ++event_count_;
  if (!CountSwitch()) return;
  CheckEventLimit();
  std::vector<int> signs = phase_.signs;
  signs[i] = 1;
  if (!done_) BeginSegment(&signs);
}

void SimulationRun::EndSliding(const char* reason, const SurfaceRates& rates) {
  const SlidingInfo info = MakeSlidingInfo(phase_.sliding, rates, reason);
  phase_.sliding = SlidingSurface();
  LogEvent(EventKind::kSlidingEnd, EventCopy::kNone, r_, x_, phase_.mode, 0.0, &info);
}

void SimulationRun::HandleStop(double t) {
  t_ = t;
  model_.Unpack(t_, y_, &r_, &x_);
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
  if ((force_break || ff_break) && t > problem_.t0) {
    LogEvent(EventKind::kBreakpoint, EventCopy::kNone, r_, x_, phase_.mode, t);
  }
  if (implementation_.sampled()) ServeSampleAt(t);
}

// ---------------------------------------------------------------------------------------------
// Sampled data (zero-order hold)

double SimulationRun::NextSampleTime() const {
  return problem_.t0 + static_cast<double>(next_sample_) * implementation_.sample_period;
}

// At a stop: the update whose delay ends now takes effect first, then a sample due now is taken
// (so that with d = h the update of t_k lands at t_{k+1} before that sample's).
void SimulationRun::ServeSampleAt(double t) {
  if (pending_ && std::abs(pending_time_ - t) <= Coincidence(t)) ApplyUpdate();
  if (done_ || std::abs(NextSampleTime() - t) > Coincidence(t)) return;
  FreezePieces();  // the law sees f and u_ff of the interval that starts here
  TakeSample();
  ++next_sample_;
  if (!done_ && implementation_.delay == 0.0) ApplyUpdate();
}

// u_k = u_d(t_k, r(t_k), x̃(t_k)) with x̃ the (noisy) measured state and the mode from (12)'s
// conditions at the sample; saturated; applied at t_k + d.
void SimulationRun::TakeSample() {
  State measured = x_;
  if (implementation_.noisy()) {
    measured(0) += implementation_.noise_std(0) * normal_(rng_);
    measured(1) += implementation_.noise_std(1) * normal_(rng_);
  }
  int mode = 0;
  if (num_switching_ > 0) {
    const std::vector<double>& s = model_.SwitchingFunctions(t_, r_, measured);
    std::vector<int> signs(num_switching_);
    for (int i = 0; i < num_switching_; ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
    mode = controller_.NextMode(signs.data(), phase_.mode);
  } else {
    mode = controller_.NextMode(nullptr, phase_.mode);
  }
  const ModelTerms m = model_.Terms(t_, r_, measured);
  const double u = controller_.Control(t_, r_, measured, m, mode);
  if (!std::isfinite(u)) {
    Fail(SimulationStatus::kModelFailure,
         "the law's input is not finite at the sample " + DescribeState(t_, r_, measured));
    return;
  }
  result_.u_requested_max = std::max(result_.u_requested_max, std::abs(u));
  pending_ = true;
  pending_u_ = model_.Saturate(u);
  pending_saturated_ = pending_u_ != u;
  pending_mode_ = mode;
  pending_time_ = t_ + implementation_.delay;
}

void SimulationRun::ApplyUpdate() {
  if (hold_saturated_) saturated_time_ += t_ - hold_start_;
  hold_start_ = t_;
  hold_saturated_ = pending_saturated_;
  pending_ = false;
  const int mode_before = phase_.mode;
  phase_.held_input = pending_u_;
  phase_.mode = pending_mode_;
  if (phase_.stuck) {  // a new input may release the plant at once (2)
    const ModelTerms m = model_.Terms(t_, r_, x_);
    if (m.f_x + phase_.held_input > 0.0) {
      phase_.stuck = false;
      LogEvent(EventKind::kLiftOff, EventCopy::kPlant, r_, x_, mode_before, t_);
    }
  }
}

void SimulationRun::TrackRequestedInput(double t) {
  State r, x;
  model_.Unpack(t, y_, &r, &x);
  const ModelTerms m = model_.Terms(t, r, x);
  const double u = model_.RequestedControl(t, r, x, m);
  result_.u_requested_max = std::max(result_.u_requested_max, std::abs(u));
  if (model_.Saturate(u) != u) saturated_time_ += t - last_track_;
  last_track_ = t;
}

void SimulationRun::ApplyImpacts(bool reference, bool plant) {
  const State r_pre = r_;
  const State x_pre = x_;
  const int mode_before = phase_.mode;
  Record(t_, r_, x_, SampleKind::kPreJump);
  if (phase_.sliding.active()) EndSliding("impact", model_.SlidingRates(t_, r_, x_));
  const double eps = plant_.restitution();
  if (reference) {
    if (integrated_) {
      r_ = plant_.Jump(State(0.0, r_(1)));  // (6b); r ∈ D means r1 = 0
    } else {
      r_ = closed_form_->Evaluate(t_, j_r_ + 1 + reference_interval_offset_);
    }
    ++j_r_;
    phase_.reference_interval = j_r_ + reference_interval_offset_;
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
  if (!phase_.sampled) phase_.mode = SelectMode(t_, r_, x_, NextStopTime(), &signs);
  Record(t_, r_, x_, SampleKind::kPostJump);
  const EventCopy copy = reference && plant ? EventCopy::kBoth
                                            : (reference ? EventCopy::kReference : EventCopy::kPlant);
  LogEvent(EventKind::kImpact, copy, r_pre, x_pre, mode_before, 0.0);
  ++event_count_;

  if (reference) {
    const ModelTerms m = model_.Terms(t_, r_, x_);
    const double a = m.f_r + m.u_ff;
    // r2⁺ = 0 means the reference reached the origin; a tiny bounce under a < 0 means its
    // impacts accumulate. Either contradicts inf |r| > 0 of Assumption 1.
    if (r_(1) <= 0.0 || ImpactsAccumulate(r_(1), a, options_.zeno_height)) {
      Fail(SimulationStatus::kReferenceViolatesAssumption1,
           "the reference's impacts accumulate or it reaches the origin (Assumption 1) at " +
               DescribeState(t_, r_, x_));
      return;
    }
  }
  if (plant) {
    const ModelTerms m = model_.Terms(t_, r_, x_);
    const double accel = m.f_x + model_.Control(t_, r_, x_, m);
    if (ImpactsAccumulate(x_(1), accel, options_.zeno_height)) {
      const double speed = x_(1);
      const double t_inf = AccumulationTime(t_, speed, accel, eps);
      LogEvent(EventKind::kZeno, EventCopy::kPlant, r_, x_, phase_.mode, t_inf);
      EnterSticking(t_inf);
    }
  }
  CheckEventLimit();
}

void SimulationRun::EnterSticking(double start_time) {
  const State x_pre = x_;
  x_ = State(0.0, 0.0);
  phase_.stuck = true;
  LogEvent(EventKind::kStick, EventCopy::kPlant, r_, x_pre, phase_.mode, start_time);
}

void SimulationRun::CheckEventLimit() {
  if (!done_ && event_count_ > options_.max_events) {
    Fail(SimulationStatus::kEventLimit,
         "more than SimulatorOptions::max_events = " + std::to_string(options_.max_events) +
             " impacts, mode switches and sliding motions, at " + DescribeState(t_, r_, x_));
  }
}

// ---------------------------------------------------------------------------------------------
// Recording

void SimulationRun::Record(double t, const State& r, const State& x, SampleKind kind) {
  ArcSample s;
  s.t = t;
  s.j_r = j_r_;
  s.j_x = j_x_;
  s.r = r;
  s.x = x;
  s.mode = model_.smooth() ? controller_.SelectMode(t, r, x) : phase_.mode;
  s.sliding_mode = phase_.sliding.active() ? phase_.sliding.mode_negative : -1;
  if (options_.record_inputs) {
    try {
      const ModelTerms m = model_.Terms(t, r, x);
      s.u = model_.Control(t, r, x, m);
      s.lambda = ContactForce(m.f_x + s.u, phase_.stuck);  // (2)
    } catch (const std::exception&) {
      // The model failed here (the run's status says so); the row keeps the state.
      s.u = s.lambda = std::numeric_limits<double>::quiet_NaN();
    }
  }
  s.kind = kind;
  recorded_ = true;
  last_recorded_ = t;
  if (observer_ != nullptr) {
    observer_->OnSample(s);
  } else {
    result_.arc.samples.push_back(s);
  }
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
  e.mode_after = phase_.mode;
  e.j_r = j_r_;
  e.j_x = j_x_;
  e.value = value;
  if (sliding != nullptr) e.sliding = *sliding;
  if (kind == EventKind::kModeSwitch) ++result_.mode_switches;
  if (observer_ != nullptr) {
    observer_->OnEvent(e);
  } else {
    result_.arc.events.push_back(e);
  }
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
      model_.Unpack(tg, y, &r, &x);
    }
    Record(tg, r, x, SampleKind::kGrid);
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
  hold_start_ = last_track_ = t_;
  if (options_.output_dt > 0.0 && options_.output_from > problem_.t0) {
    next_grid_ = static_cast<long>(std::ceil((options_.output_from - problem_.t0) / options_.output_dt));
  }
  x_ = problem_.x0;
  if (closed_form_ != nullptr) reference_interval_offset_ = closed_form_->IntervalAt(t_);
  phase_.reference_interval = reference_interval_offset_;
  r_ = integrated_ ? problem_.r0 : closed_form_->Evaluate(t_, reference_interval_offset_);
  FreezePieces();
  phase_.mode = -1;  // no mode yet (TrackingController::NextMode)
  phase_.mode = SelectMode(t_, r_, x_, NextStopTime(), &phase_.signs);
  try {
    if (num_switching_ > 0) {
      std::vector<double> probe(num_switching_);
      has_rates_ = controller_.SwitchingRates(t_, r_, x_, r_, x_, probe.data());
    }
    // A sampled law reads its first sample at t0 (with d = 0 it acts at once), before the rest
    // check and the first row.
    if (implementation_.sampled()) ServeSampleAt(t_);
    if (x_.norm() == 0.0) {  // at rest on the constraint: stuck while f + u ≤ 0 (2)
      const ModelTerms m = model_.Terms(t_, r_, x_);
      if (m.f_x + model_.Control(t_, r_, x_, m) <= 0.0) EnterSticking(t_);
    }
    SampleGridUpTo(t_);  // the grid row at t0 is the initial state, before any jump at t0
    if (options_.output_dt <= 0.0 || options_.output_from > t_) Record(t_, r_, x_, SampleKind::kStart);
    CreateIntegrators();
    const bool reference_in_d = integrated_ && r_(0) == 0.0 && r_(1) < 0.0;
    const bool plant_in_d = !phase_.stuck && x_(0) == 0.0 && x_(1) < 0.0;
    if (integrated_ && r_.norm() == 0.0) {
      Fail(SimulationStatus::kReferenceViolatesAssumption1,
           "the reference starts at the origin (Assumption 1): " + DescribeState(t_, r_, x_));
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
        if (integrator_->Dense(t_, y_good)) model_.Unpack(t_, y_good, &r_, &x_);
        const std::string error = integrator_->LastError();
        const std::string detail = error.empty() ? "" : " [" + error + "]";
        if (!model_.error().empty()) {
          Fail(SimulationStatus::kModelFailure,
               model_.error() + " (" + ToString(options_.method) + ": " + CvodeFlagName(flag) +
                   detail + ")");
        } else {
          Fail(SimulationStatus::kSolverFailure,
               "the " + ToString(options_.method) + " integrator failed with " +
                   CvodeFlagName(flag) + detail + " at " + DescribeState(t_, r_, x_));
        }
        break;
      }
      // A step's grid rows are recorded at once; a root's only up to the event (HandleRoots),
      // which may lie before the return when it was a root the step-end check missed.
      if (flag != kStepRoot) SampleGridUpTo(tret);
      if (!model_.error().empty()) {
        // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
        // would retry with ever smaller steps: a model that threw or gave NaN ends the run.
        t_ = tret;
        model_.Unpack(t_, y_, &r_, &x_);
        Fail(SimulationStatus::kModelFailure, model_.error());
        break;
      }
      if (++steps_ > options_.max_steps) {
        t_ = tret;
        model_.Unpack(t_, y_, &r_, &x_);
        Fail(SimulationStatus::kSolverFailure,
             "CV_TOO_MUCH_WORK: more than SimulatorOptions::max_steps = " +
                 std::to_string(options_.max_steps) + " steps, at " + DescribeState(t_, r_, x_));
        break;
      }
      if (!implementation_.sampled()) TrackRequestedInput(tret);
      const bool plain = flag != kStepRoot && flag != kStepStop;
      if (flag == kStepRoot) {
        HandleRoots(tret);
      } else if (flag == kStepStop) {
        HandleStop(tret);
      } else {
        t_ = last_return_ = tret;
      }
      // After every step, also one that ended at an event (a sampled law's every step does).
      if (!done_ && observer_ != nullptr && !observer_->KeepGoing(t_)) {
        if (plain) model_.Unpack(t_, y_, &r_, &x_);  // after an event r_, x_ are current
        Fail(SimulationStatus::kInterrupted, "interrupted at t = " + FormatShortest(t_));
      }
    }
  } catch (const SundialsError& e) {
    Fail(SimulationStatus::kSolverFailure, std::string(e.what()) + " at t = " + FormatShortest(t_));
  } catch (const std::exception& e) {
    Fail(SimulationStatus::kModelFailure, std::string("the model threw: ") + e.what());
  }
  if (implementation_.sampled() && hold_saturated_) saturated_time_ += t_ - hold_start_;
  if (t_ > problem_.t0) result_.saturated_fraction = saturated_time_ / (t_ - problem_.t0);
  if (flow_integrator_) flow_integrator_->AddStatistics(&result_.stats);
  if (sliding_integrator_) sliding_integrator_->AddStatistics(&result_.stats);
  result_.end_time = t_;
  result_.start_time = problem_.t0;
  result_.requested_end = problem_.t_end;
  result_.reference_jumps = j_r_;
  result_.plant_jumps = j_x_;
  if (!recorded_ || last_recorded_ != t_) Record(t_, r_, x_, SampleKind::kEnd);
  result_.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(result_);
}

}  // namespace

HybridSimulator::HybridSimulator(const SimulatorOptions& options) : options_(options) {
  ThrowIfInvalid(options_);
}

SimulationResult HybridSimulator::Simulate(const HybridProblem& problem,
                                           ArcObserver* observer) const {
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
  SimulationRun run(problem, options_, observer);
  return run.Run();
}

}  // namespace hytrack
