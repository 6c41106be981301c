#include "hytrack/solver/simulation_run.h"

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/root_layout.h"

// SimulationRun, continued: what ends a segment (a root of the event set, a stop time) and what
// happens then (an impact of either copy and the contact phase, a mode switch, a sliding motion
// on a switching surface, a breakpoint, a sample). The loop and the segments are in
// simulation_run.cc.

namespace hytrack {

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
      if (t_ > stop_time_) {  // the return lay in the stop window: Step begins a segment
        TakeStopBeforeRoot();
        model_.Unpack(t_, y_, &r_, &x_);
      }
      return;
    }
    ++result_.stats.certified_roots;
  }
  SampleGridUpTo(t);  // the grid up to the event, from the step's dense output
  t_ = t;
  if (t_ > stop_time_) TakeStopBeforeRoot();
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
      std::vector<int>& signs = exit_signs_;  // scratch members: no allocation per event
      signs = phase_.signs;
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
  std::vector<int>& signs = switch_signs_;
  signs = phase_.signs;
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
      std::vector<int>& plus = plus_signs_;
      std::vector<int>& minus = minus_signs_;
      plus = signs;
      minus = signs;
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
  std::vector<int>& signs = sliding_signs_;
  signs = phase_.signs;
  signs[i] = 1;
  if (!done_) BeginSegment(&signs);
}

void SimulationRun::EndSliding(const char* reason, const SurfaceRates& rates) {
  const SlidingInfo info = MakeSlidingInfo(phase_.sliding, rates, reason);
  phase_.sliding = SlidingSurface();
  LogEvent(EventKind::kSlidingEnd, EventCopy::kNone, r_, x_, phase_.mode, 0.0, &info);
}

// A root in the stop window (StopWindow) lies δ = t_ − stop_time_ ≤ 64 ulp past the breakpoint,
// found on the old pieces' flow. The breakpoint comes first, at its own time, as when the root is
// found after a restart there: it is logged at stop_time_, the new pieces are frozen, and the
// state is moved to the new pieces' flow, y += δ (F_new(y) − F_old(y)) (exact to O(δ²): a piece
// changes only b of ẏ = A y + b), so that neither copy is re-phased by the merge. The jump or
// switch that follows sees the new pieces; a segment begins after it in any case.
void SimulationRun::TakeStopBeforeRoot() {
  const double t_root = t_;
  const double delta = t_root - stop_time_;
  double f_old[4], f_new[4];
  const bool corrected = model_.RightHandSide(t_root, y_, f_old) == 0;
  t_ = stop_time_;
  model_.Unpack(t_, y_, &r_, &x_);
  ProcessStopAt(t_);
  t_ = t_root;
  stop_time_ = kInf;  // consumed
  stop_in_root_ = true;
  if (done_) return;
  FreezePieces();
  if (corrected && model_.RightHandSide(t_root, y_, f_new) == 0) {
    for (int i = 0; i < model_.Size(); ++i) y_[i] += delta * (f_new[i] - f_old[i]);
  }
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
  if (uses_history_ && !phase_.sampled && !done_) {
    // A delayed detection of the plant's impact, or the end of a window (reference spreading).
    const int mode = controller_.HistoryMode(t, phase_.history);
    if (mode != phase_.mode) {
      const int old_mode = phase_.mode;
      phase_.mode = mode;
      LogEvent(EventKind::kModeSwitch, EventCopy::kNone, r_, x_, old_mode, 0.0);
      ++event_count_;
      CheckEventLimit();
    }
  }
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
    phase_.history.reference_jumps = j_r_;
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
    phase_.history.AddPlantImpact(t_);
  }
  std::vector<int>& signs = impact_signs_;
  signs.assign(num_switching_, 1);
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

}  // namespace hytrack
