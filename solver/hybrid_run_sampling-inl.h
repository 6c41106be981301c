#pragma once

/// @file
/// (internal) HybridRun, continued: the sampled-data implementation of the law (its samples and
/// delayed updates are stop times; SampledInput keeps the clock, the hold and the noise), what
/// a continuous law asks for, and the recording of rows and events.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/hybrid_run.h"

namespace hytrack {

// At a stop: the update whose delay ends now takes effect first, then a sample due now is taken
// (so that with d = h the update of t_k lands at t_{k+1} before that sample's).
template <int N>
void HybridRun<N>::ServeSampleAt(double t) {
  if (input_.UpdateDueAt(t, Coincidence(t))) ApplyUpdate();
  if (done_ || !input_.SampleDueAt(t, Coincidence(t))) return;
  FreezePieces();  // the law sees the model's and the feedforward's pieces of the interval that starts here
  TakeSample();
  if (!done_ && problem_.implementation.delay == 0.0) ApplyUpdate();
}

// u_k = u_d(t_k, r(t_k), x̃(t_k)) with x̃ the (noisy) measured state, M and h at x̃ and the mode
// from the law's rule at the sample; saturated; applied at t_k + d.
template <int N>
void HybridRun<N>::TakeSample() {
  const int n = model_.n();
  model_.ReferenceAcceleration(t_, &c_);
  Vec q = c_.q, v = c_.v;
  model_.LawState(c_, &q, &v);
  Eigen::VectorXd state(2 * n);
  for (int i = 0; i < n; ++i) {
    state(i) = q(i);
    state(n + i) = v(i);
  }
  const Eigen::VectorXd measured = input_.Measure(state);
  for (int i = 0; i < n; ++i) {
    q(i) = measured(i);
    v(i) = measured(n + i);
  }
  typename Model::Terms x;
  model_.PlantTerms(t_, q, v, &x);
  int mode = 0;
  if (law_ != nullptr) {
    const int k = law_->NumSwitchingFunctions();
    if (k > 0) {
      std::vector<double> s(static_cast<std::size_t>(k));
      sample_signs_.resize(s.size());
      law_->SwitchingFunctions(model_.MakeLawInput(t_, c_, q, v, x), s.data());
      for (std::size_t i = 0; i < s.size(); ++i) sample_signs_[i] = s[i] >= 0.0 ? 1 : -1;
      mode = law_->NextMode(sample_signs_.data(), phase_.mode);
    } else if (uses_history_) {
      mode = law_->HistoryMode(t_, phase_.history);
    } else {
      mode = law_->NextMode(nullptr, phase_.mode);
    }
  }
  Input u = Input::Zero(model_.num_inputs());
  model_.LawControl(t_, c_, q, v, x, mode, &u);
  result_.u_requested_max = std::max(result_.u_requested_max, u.cwiseAbs().maxCoeff());
  SampledInput::Update update;
  Input applied = u;
  model_.Saturate(&applied);
  update.u = applied;
  update.saturated = applied != u;
  update.mode = mode;
  input_.Schedule(t_, update);
}

template <int N>
void HybridRun<N>::ApplyUpdate() {
  const SampledInput::Update update = input_.Apply(t_);
  phase_.held_input = update.u;
  phase_.mode = update.mode;
  // A held input that releases a plant in contact does so in BeginSegment, after every stop at t_.
}

template <int N>
void HybridRun<N>::TrackRequestedInput(double t) {
  Copies& c = side_;
  model_.Unpack(t, y_.data(), &c);
  model_.ReferenceAcceleration(t, &c);
  Vec q = c.q, v = c.v;
  model_.LawState(c, &q, &v);
  typename Model::Terms x;
  model_.PlantTerms(t, q, v, &x);
  Input u = Input::Zero(model_.num_inputs());
  model_.RequestedControl(t, c, q, v, x, &u);
  if (u.size() > 0) result_.u_requested_max = std::max(result_.u_requested_max, u.cwiseAbs().maxCoeff());
  Input applied = u;
  model_.Saturate(&applied);
  input_.TrackContinuous(t, applied != u);
}

template <int N>
void HybridRun<N>::Record(double t, SampleKind kind) {
  recorder_.Record(t, j_r_, j_x_, &c_, kind);
}

// The grid up to t from the current segment's dense output (at the start: the initial state).
template <int N>
void HybridRun<N>::SampleGridUpTo(double t) {
  recorder_.GridUpTo(t, j_r_, j_x_, &c_, integrator_);
}

template <int N>
void HybridRun<N>::LogEvent(EventKind kind, EventCopy copy, const Copies& pre, int mode_before, double value,
                            const SlidingInfo* sliding) {
  HybridEvent& e = recorder_.NewEvent();
  e.t = t_;
  e.kind = kind;
  e.copy = copy;
  if (model_.has_reference()) {
    e.pre.r_q = pre.r_q;
    e.pre.r_v = pre.r_v;
    e.post.r_q = c_.r_q;
    e.post.r_v = c_.r_v;
  }
  e.pre.q = pre.q;
  e.pre.v = pre.v;
  e.post.q = c_.q;
  e.post.v = c_.v;
  e.mode_before = mode_before;
  e.mode_after = phase_.mode;
  e.j_r = j_r_;
  e.j_x = j_x_;
  e.value = value;
  e.sliding = sliding != nullptr ? *sliding : SlidingInfo();
  if (kind == EventKind::kModeSwitch) ++result_.mode_switches;
  recorder_.Commit();
}

template <int N>
void HybridRun<N>::Fail(SimulationStatus status, const std::string& message) {
  done_ = true;
  result_.status = status;
  result_.message = message;
}

}  // namespace hytrack
