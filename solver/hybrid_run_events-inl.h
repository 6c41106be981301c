#pragma once

/// @file
/// (internal) HybridRun, continued: what ends a segment (a root of the event set, a stop time)
/// and what happens then (an impact of either copy and persistent contact, a mode switch, a
/// sliding motion on a switching surface, a breakpoint, a sample).

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hytrack/models/validation.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/hybrid_run.h"
#include "hytrack/solver/root_layout.h"

namespace hytrack {
namespace internal {

// A mode switch's event value: the index of the first switching function whose sign differs
// between `before` and `after`, −1 when none does.
inline int FirstChangedSign(const std::vector<int>& before, const std::vector<int>& after) {
  for (std::size_t i = 0; i < before.size() && i < after.size(); ++i) {
    if (before[i] != after[i]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace internal

template <int N>
void HybridRun<N>::HandleRoots(double t) {
  integrator_->RootsFound(roots_found_.data());
  const RootLayout& layout = event_set_.layout();
  bool primary = false;
  for (int slot = 0; slot < layout.NumPrimaries(); ++slot) primary = primary || roots_found_[static_cast<std::size_t>(slot)] != 0;
  if (!primary) {  // an extremum (a companion's root): did a function cross before it?
    if (!event_set_.CertifyExtremum(*integrator_, last_return_, t, y_.data(), &roots_found_, &t)) {
      SampleGridUpTo(t);  // it stayed on its side: the segment goes on
      t_ = last_return_ = t;
      if (t_ > stop_time_) {  // the return lay in the stop window: Step begins a segment
        TakeStopBeforeRoot();
        Unpack();
      }
      return;
    }
    ++result_.stats.certified_roots;
  }
  SampleGridUpTo(t);  // the grid up to the event, from the step's dense output
  t_ = t;
  if (t_ > stop_time_) TakeStopBeforeRoot();
  Unpack();
  // An impact needs the copy to move into the constraint, γ⁻ < 0 (the jump set of (1b)): a
  // root of g_N at rounding level with γ ≥ 0, just after a jump put the copy on the
  // constraint, is none.
  const bool reference_root = integrated_ && roots_found_[RootLayout::kReference] < 0;
  const bool plant_root = !phase_.contact && roots_found_[RootLayout::kPlant] < 0;
  const bool reference_impact = reference_root && model_.NormalVelocity(c_.r_q, c_.r_v) < 0.0;
  // Within rounding of a lift-off the plant has not left yet: its root of g_N there is the
  // rounding of the contact force's root, not an impact. It leaves from the constraint again.
  const bool at_lift_off = t_ - last_lift_off_ <= Coincidence(t_);
  const bool plant_impact = plant_root && !at_lift_off && model_.NormalVelocity(c_.q, c_.v) < 0.0;
  const bool lift_off = phase_.contact && roots_found_[RootLayout::kLiftOff] < 0;
  if (plant_root && at_lift_off && !reference_impact) {
    model_.Impact(&c_.q, &c_.v, 0.0);  // back onto the constraint, γ = 0
    BeginSegment();
    return;
  }

  if (reference_impact || plant_impact) {
    ApplyImpacts(reference_impact, plant_impact);  // ends a sliding motion first
    if (!done_) BeginSegment();
    return;
  }
  if (lift_off) {
    LiftOff();
    BeginSegment();
    return;
  }
  if (phase_.sliding.active()) {
    const bool leave_positive = roots_found_[static_cast<std::size_t>(layout.ExitPositive())] < 0;
    const bool leave_negative = roots_found_[static_cast<std::size_t>(layout.ExitNegative())] < 0;
    if (leave_positive || leave_negative) {
      // α reached 1 (F₊ turns away from the surface) or 0 (F₋ does): leave into that side.
      const int i = phase_.sliding.function;
      EndSliding(leave_positive ? "alpha = 1" : "alpha = 0", model_.SlidingRates(t_, &c_));
      std::vector<int>& signs = exit_signs_;  // scratch members: no allocation per event
      signs = phase_.signs;
      signs[static_cast<std::size_t>(i)] = leave_positive ? 1 : -1;
      if (CountSwitch()) BeginSegment(&signs);
      return;
    }
  }
  HandleSwitchingRoots();
}

template <int N>
void HybridRun<N>::HandleSwitchingRoots() {
  if (num_switching_ == 0) return;
  bool fired = false;
  std::vector<int>& signs = switch_signs_;
  signs = phase_.signs;
  const std::vector<double>& s = model_.SwitchingFunctionsAt(t_, &c_);
  const RootLayout& layout = event_set_.layout();
  for (int i = 0; i < num_switching_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const int found = roots_found_[static_cast<std::size_t>(layout.Switch(i))];
    if (found != 0) {
      signs[k] = found > 0 ? 1 : -1;  // the sign it crossed to
      fired = true;
    } else if (phase_.sliding.function != i) {
      signs[k] = s[k] >= 0.0 ? 1 : -1;
    }
  }
  if (!fired) return;  // nothing this run watches changed: continue the same segment
  if (phase_.sliding.active()) {
    // Another switching function changed the law's partition (law (12): the sign of γ_r
    // selects the watched surface): the motion ends, s_i taking the side F₊ points to.
    const int i = phase_.sliding.function;
    const SurfaceRates rates = model_.SlidingRates(t_, &c_);
    EndSliding("partition", rates);
    signs[static_cast<std::size_t>(i)] = rates.positive >= 0.0 ? 1 : -1;
    if (CountSwitch()) BeginSegment(&signs);
    return;
  }
  // A sliding motion? Both fields across the surface that fired point into it. Not in contact:
  // the plant stays on the constraint under either field, and u acts only through the contact
  // force, so the mode simply switches.
  if (!phase_.contact) {
    for (int i = 0; i < num_switching_; ++i) {
      if (roots_found_[static_cast<std::size_t>(layout.Switch(i))] == 0) continue;
      std::vector<int>& plus = plus_signs_;
      std::vector<int>& minus = minus_signs_;
      plus = signs;
      minus = signs;
      plus[static_cast<std::size_t>(i)] = 1;
      minus[static_cast<std::size_t>(i)] = -1;
      const int mode_positive = law_->NextMode(plus.data(), phase_.mode);
      const int mode_negative = law_->NextMode(minus.data(), phase_.mode);
      if (mode_positive == mode_negative) continue;
      model_.ReferenceAcceleration(t_, &c_);
      Vec q = c_.q, v = c_.v;
      model_.LawState(c_, &q, &v);
      typename Model::Terms x;
      model_.PlantTerms(t_, q, v, &x);
      SurfaceRates rates;
      if (!model_.RatesAcross(t_, c_, q, v, x, i, mode_positive, mode_negative, &rates) ||
          ClassifySurface(rates) != SurfaceKind::kAttractive) {
        continue;
      }
      if (options_.switching == SwitchingRule::kStop) {
        std::ostringstream m;
        m << "a sliding motion begins on the switching surface s_" << i << " = 0 between modes "
          << law_->ModeName(mode_positive) << " and " << law_->ModeName(mode_negative)
          << " (ds/dt = " << rates.positive << " in " << law_->ModeName(mode_positive) << ", " << rates.negative
          << " in " << law_->ModeName(mode_negative) << ") at " << DescribeNow()
          << "; solver.switching = stop ends the run here";
        Fail(SimulationStatus::kChattering, m.str());
        return;
      }
      phase_.signs = plus;
      EnterSliding(i, mode_positive, mode_negative, rates);
      return;
    }
  }
  const int new_mode = law_->NextMode(signs.data(), phase_.mode);
  if (new_mode == phase_.mode) {
    phase_.signs = signs;
    const std::vector<char> before = phase_.watched;
    UpdateWatched();
    if (before == phase_.watched) return;  // same mode and same watched set: no restart needed
    BeginSegment(&signs);
    return;
  }
  const int old_mode = phase_.mode;
  phase_.mode = new_mode;
  LogEvent(EventKind::kModeSwitch, EventCopy::kNone, c_, old_mode, internal::FirstChangedSign(signs, phase_.signs));
  ++event_count_;
  if (!CountSwitch()) return;
  CheckEventLimit();
  if (!done_) BeginSegment(&signs);
}

// Counts a mode switch or a sliding entry or exit towards the chattering limit: more than
// chattering_switches of them within any window of chattering_window seconds ends the run.
// False when it did.
template <int N>
bool HybridRun<N>::CountSwitch() {
  switch_times_.push_back(t_);
  const std::size_t limit = static_cast<std::size_t>(options_.chattering_switches);
  while (switch_times_.size() > limit + 1) switch_times_.pop_front();
  if (switch_times_.size() <= limit || t_ - switch_times_.front() > options_.chattering_window) return true;
  std::ostringstream m;
  m << "chattering: more than " << options_.chattering_switches << " mode switches within "
    << FormatShortest(options_.chattering_window) << " s, at " << DescribeNow();
  if (!has_rates_) {
    m << " (the law " << law_->Name() << " gives no SwitchingRates, so a sliding motion on "
      << "its switching surfaces cannot be continued)";
  }
  Fail(SimulationStatus::kChattering, m.str());
  return false;
}

namespace internal {

inline SlidingInfo MakeSlidingInfo(const SlidingSurface& surface, const SurfaceRates& rates, const char* reason) {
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

}  // namespace internal

template <int N>
void HybridRun<N>::EnterSliding(int i, int mode_positive, int mode_negative, const SurfaceRates& rates) {
  const int mode_before = phase_.mode;
  phase_.sliding = SlidingSurface{i, mode_positive, mode_negative};
  phase_.mode = mode_positive;
  const SlidingInfo info = internal::MakeSlidingInfo(phase_.sliding, rates, "");
  LogEvent(EventKind::kSlidingStart, EventCopy::kNone, c_, mode_before, i, &info);
  ++event_count_;
  if (!CountSwitch()) return;
  CheckEventLimit();
  std::vector<int>& signs = sliding_signs_;
  signs = phase_.signs;
  signs[static_cast<std::size_t>(i)] = 1;
  if (!done_) BeginSegment(&signs);
}

template <int N>
void HybridRun<N>::EndSliding(const char* reason, const SurfaceRates& rates) {
  const SlidingInfo info = internal::MakeSlidingInfo(phase_.sliding, rates, reason);
  phase_.sliding = SlidingSurface();
  LogEvent(EventKind::kSlidingEnd, EventCopy::kNone, c_, phase_.mode, info.function, &info);
}

// A root in the stop window (StopWindow) lies δ = t_ − stop_time_ ≤ 64 ulp past the breakpoint,
// found on the old pieces' flow. The breakpoint comes first, at its own time, as when the root is
// found after a restart there: it is logged at stop_time_, the new pieces are frozen, and the
// state is moved to the new pieces' flow, y += δ (F_new(y) − F_old(y)) (exact to O(δ²): a piece
// changes only b of ẏ = A y + b), so that neither copy is re-phased by the merge. The jump or
// switch that follows sees the new pieces; a segment begins after it in any case.
template <int N>
void HybridRun<N>::TakeStopBeforeRoot() {
  const double t_root = t_;
  const double delta = t_root - stop_time_;
  const bool corrected = model_.RightHandSide(t_root, y_.data(), f_old_.data()) == 0;
  t_ = stop_time_;
  Unpack();
  ProcessStopAt(t_);
  t_ = t_root;
  stop_time_ = kInf;  // consumed
  stop_in_root_ = true;
  if (done_) return;
  FreezePieces();
  if (corrected && model_.RightHandSide(t_root, y_.data(), f_new_.data()) == 0) {
    for (std::size_t i = 0; i < y_.size(); ++i) y_[i] += delta * (f_new_[i] - f_old_[i]);
  }
  model_.set_error("");
}

template <int N>
void HybridRun<N>::HandleStop(double t) {
  t_ = t;
  Unpack();
  BeginSegment();  // processes the stop just reached
}

template <int N>
void HybridRun<N>::ProcessStopAt(double t) {
  if (t >= problem_.t_end - Coincidence(problem_.t_end)) {
    done_ = true;
    result_.status = SimulationStatus::kReachedEnd;
    return;  // a sliding motion still going on stays open
  }
  if (closed_form_ && std::abs(t - reference_->ImpactTime(phase_.flight)) <= Coincidence(t)) {
    ApplyImpacts(true, false);
    if (done_) return;
  }
  if (basis_ && integrated_ && std::abs(t - reference_->ImpactTime(basis_flight_)) <= Coincidence(t)) {
    ++basis_flight_;  // the time basis describes the next flight from here (set at the restart)
    c_.uff_from_basis = false;  // until then u_ff is the reference's own at t
  }
  const double before = t - 2.0 * Coincidence(t);
  auto breaks = [&](double next) { return std::abs(next - t) <= Coincidence(t); };
  const bool model_break = breaks(problem_.model->NextBreakpoint(before));
  const bool reference_break = reference_ != nullptr && breaks(reference_->NextBreakpoint(before));
  const bool law_break = law_ != nullptr && breaks(law_->NextBreakpoint(before));
  if ((model_break || reference_break || law_break) && t > problem_.t0) {
    LogEvent(EventKind::kBreakpoint, EventCopy::kNone, c_, phase_.mode, t);
  }
  if (problem_.implementation.sampled()) ServeSampleAt(t);
  if (uses_history_ && !phase_.sampled && !done_) {
    // A delayed detection of the plant's impact, or the end of a window (reference spreading).
    const int mode = law_->HistoryMode(t, phase_.history);
    if (mode != phase_.mode) {
      const int old_mode = phase_.mode;
      phase_.mode = mode;
      LogEvent(EventKind::kModeSwitch, EventCopy::kNone, c_, old_mode, -1.0);  // by the history, not a function
      ++event_count_;
      CheckEventLimit();
    }
  }
}

template <int N>
void HybridRun<N>::ApplyImpacts(bool reference, bool plant) {
  pre_ = c_;
  const int mode_before = phase_.mode;
  Record(t_, SampleKind::kPreJump);
  if (phase_.sliding.active()) EndSliding("impact", model_.SlidingRates(t_, &c_));
  double gamma = 0.0;
  if (reference) {
    if (integrated_) {
      gamma = model_.Impact(&c_.r_q, &c_.r_v, restitution_);  // (6b)
    } else {
      gamma = model_.NormalVelocity(c_.r_q, c_.r_v);
      ++phase_.flight;
      if (basis_) {
        basis_flight_ = phase_.flight;
        SetBasis();
      }
      model_.UnpackReference(t_, y_.data(), &c_);  // the closed form's next flight at t
    }
    ++j_r_;
    phase_.history.reference_jumps = j_r_;
    if (integrated_ && reference_->HasClosedForm()) {
      const double exact = reference_->ImpactTime(flight_offset_ + j_r_ - 1);
      result_.reference_impact_drift = std::max(result_.reference_impact_drift, std::abs(t_ - exact));
    }
  }
  if (plant) {
    gamma = model_.Impact(&c_.q, &c_.v, restitution_);  // (6c)
    ++j_x_;
    phase_.history.AddPlantImpact(t_);
  }
  std::vector<int>& signs = impact_signs_;
  signs.assign(static_cast<std::size_t>(num_switching_), 1);
  if (!phase_.sampled) phase_.mode = SelectMode(t_, &c_, NextStopTime(), &signs);
  Record(t_, SampleKind::kPostJump);
  const EventCopy copy = reference && plant ? EventCopy::kBoth : (reference ? EventCopy::kReference : EventCopy::kPlant);
  LogEvent(EventKind::kImpact, copy, pre_, mode_before, gamma);
  ++event_count_;

  if (reference) {
    // γ_r⁺ = 0 means the reference came to rest on the constraint; a tiny bounce under a
    // normal acceleration into it means its impacts accumulate. Either contradicts inf |r| > 0
    // of Assumption 1.
    model_.ReferenceAcceleration(t_, &c_);
    typename Model::Row W;
    model_.GapJacobian(c_.r_q, &W);
    const double gamma_post = W.dot(c_.r_v);
    const double normal_acceleration =
        W.dot(c_.r_a) + (model_.linear_constraint() ? 0.0 : model_.model().CalcGapBias(c_.r_q, c_.r_v));
    if (gamma_post <= 0.0 || ImpactsAccumulate(gamma_post, normal_acceleration, options_.zeno_height)) {
      Fail(SimulationStatus::kReferenceViolatesAssumption1,
           "the reference's impacts accumulate or it comes to rest on the constraint (Assumption 1) at " +
               DescribeNow() + (integrated_ ? " (its phase drifted from the closed form; use the closed form)" : ""));
      return;
    }
  }
  if (plant) {
    const double gamma_post = model_.NormalVelocity(c_.q, c_.v);
    const double accel = model_.NormalAcceleration(t_, &c_);
    if (ImpactsAccumulate(gamma_post, accel, options_.zeno_height)) {
      EnterContact(AccumulationTime(t_, gamma_post, accel, restitution_), true);
    }
  }
  CheckEventLimit();
}

// Persistent contact from t_, whose start is `start_time` (t∞ after accumulated impacts, with a
// zeno event first; t_ for a start at rest): the normal velocity is removed along M⁻¹Wᵀ (a
// plastic impact; for the 1-DOF plant x = (0, 0)), if the contact force then presses (λ ≥ 0).
template <int N>
void HybridRun<N>::EnterContact(double start_time, bool accumulated) {
  pre_ = c_;
  model_.Impact(&c_.q, &c_.v, 0.0);
  phase_.contact = true;
  if (model_.ContactForce(t_, &c_) < 0.0) {
    phase_.contact = false;  // it would pull: the plant leaves at once
    return;
  }
  if (accumulated) LogEvent(EventKind::kZeno, EventCopy::kPlant, pre_, phase_.mode, start_time);
  LogEvent(EventKind::kStick, EventCopy::kPlant, pre_, phase_.mode, start_time);
}

// The contact force fell to zero: the plant leaves the constraint. A drift of the contact
// phase may leave a slightly inward normal velocity; it is removed (along M⁻¹Wᵀ), so that the
// plant does not graze the constraint again within rounding of the lift-off.
template <int N>
void HybridRun<N>::LiftOff() {
  // The plant leaves from the constraint: its state on it (the stabilisation's drift removed,
  // for n = 1 exactly (0, 0)), so that g_N starts at zero and its root is not taken again.
  Vec q = c_.q, v = c_.v;
  model_.LawState(c_, &q, &v);
  c_.q = q;
  c_.v = v;
  phase_.contact = false;
  last_lift_off_ = t_;
  if (model_.NormalVelocity(c_.q, c_.v) < 0.0) model_.Impact(&c_.q, &c_.v, 0.0);
  LogEvent(EventKind::kLiftOff, EventCopy::kPlant, c_, phase_.mode, t_);
}

template <int N>
void HybridRun<N>::CheckEventLimit() {
  if (!done_ && event_count_ > options_.max_events) {
    Fail(SimulationStatus::kEventLimit, "more than SimulatorOptions::max_events = " + std::to_string(options_.max_events) +
                                            " impacts, mode switches and sliding motions, at " + DescribeNow());
  }
}

}  // namespace hytrack
