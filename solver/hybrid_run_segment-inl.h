#pragma once

// (internal) HybridRun's segment set-up: the integrators of a segment, its stop time and stop
// window, its key for the exact flow's memo, the law's mode at its start and its frozen pieces.
// Definitions of members declared in hybrid_run.h.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/hybrid_run.h"

namespace hytrack {

// Filippov's field is not affine (α is a ratio of the two rates), but under method affine it is
// built from affine fields and a quadratic surface: its series (an affine integrator with the
// sides' fields, affine_sliding_flow.cc) carries a sliding segment like any other. A segment
// whose field is not of that kind (a user's law whose surface is not quadratic in the state) is
// integrated by CVODE Adams with the run's tolerances instead (BeginSegment).
template <int N>
SegmentIntegrator* HybridRun<N>::SlidingIntegrator() {
  if (options_.method != IntegrationMethod::kAffine) return flow_integrator_.get();
  if (!sliding_series_) {
    sliding_system_ = system_;
    sliding_system_.side_rhs = &HybridRun::SideRightHandSide;
    sliding_system_.surface = &HybridRun::SurfaceFunction;
    sliding_system_.sliding_stabilization = model_.sliding_stabilization();
    if (system_.size <= 4) {
      sliding_series_ = std::make_unique<AffineFlowIntegrator>(sliding_system_, options_);
    } else {
      sliding_series_ = std::make_unique<WideAffineFlowIntegrator>(sliding_system_, options_);
    }
  }
  return sliding_series_.get();
}

template <int N>
SegmentIntegrator* HybridRun<N>::CvodeSlidingIntegrator() {
  if (!sliding_integrator_) {
    SimulatorOptions adams = options_;
    adams.method = IntegrationMethod::kAdams;
    sliding_integrator_ = std::make_unique<CvodeIntegrator>(system_, adams, t_, y_.data(), problem_.t_end);
  }
  return sliding_integrator_.get();
}

// Under method affine the reference copy follows its exact flow on a sliding segment that
// CVODE integrates, too (ReferenceFlow); on the other segments the affine integrator's own
// series carries it. Without this, CVODE's error in r (~rtol) would grow ~3.5× per period
// afterwards.
template <int N>
void HybridRun<N>::FollowExactReference() {
  model_.set_reference_flow(nullptr);
  if (options_.method != IntegrationMethod::kAffine || !integrated_ || !phase_.sliding.active() ||
      integrator_ != sliding_integrator_.get()) {
    return;
  }
  const int n = model_.n();
  const double t = t_;
  Copies probe = c_;
  auto field = [this, t, n, probe](const Eigen::VectorXd& r) mutable {
    probe.r_q = r.head(n);
    probe.r_v = r.tail(n);
    model_.ReferenceAcceleration(t, &probe);
    Eigen::VectorXd dr(2 * n);
    dr << probe.r_v, probe.r_a;
    return dr;
  };
  Eigen::VectorXd r0(2 * n);
  r0 << c_.r_q, c_.r_v;
  if (reference_flow_.Start(t_, r0, field)) model_.set_reference_flow(&reference_flow_);
}

template <int N>
double HybridRun<N>::NextStopTime() const {
  double stop = std::min(problem_.t_end, problem_.model->NextBreakpoint(t_));
  if (reference_ != nullptr) stop = std::min(stop, reference_->NextBreakpoint(t_));
  if (law_ != nullptr) stop = std::min(stop, law_->NextBreakpoint(t_));
  if (closed_form_) stop = std::min(stop, reference_->ImpactTime(phase_.flight));
  if (basis_ && integrated_) stop = std::min(stop, reference_->ImpactTime(basis_flight_));
  stop = std::min(stop, input_.NextStopTime());
  if (uses_history_ && !problem_.implementation.sampled()) stop = std::min(stop, law_->NextHistoryTime(t_, phase_.history));
  return stop;
}

// A root that follows a breakpoint of the model or of the feedforward within Coincidence is the
// same event time, as one that lands just before it already is: the integrator reports it past
// the stop (SegmentIntegrator::SetStopWindow) and HandleRoots takes the breakpoint first
// (TakeStopBeforeRoot). That saves a restart whose first step would find the root again: the
// integrated reference lands an ulp or two after (14)'s breakpoints k·T, and law (12)'s
// s_0 = r2 crosses an ulp after the apex breakpoint. Not for the horizon (a root after t_end is
// not the run's), a sample, a delayed detection or a closed-form impact: those are met at their
// own time.
template <int N>
double HybridRun<N>::StopWindow() const {
  if (problem_.implementation.sampled() || uses_history_ || !integrated_) return 0.0;
  if (stop_time_ >= problem_.t_end - Coincidence(problem_.t_end)) return 0.0;
  return Coincidence(stop_time_);
}

// The discrete phase that selects the segment's right-hand side and root functions: the mode,
// the model's and the feedforward's pieces, persistent contact, the held input and the
// switching functions' signs and watch flags (which slots the event set uses). Empty, so that
// nothing is kept, while sliding (Filippov's field), for laws whose mode follows the impact
// history and with a closed-form reference; and not computed for CVODE, which keeps nothing
// across restarts.
template <int N>
const std::vector<double>& HybridRun<N>::SegmentKey() {
  segment_key_.clear();
  if (options_.method != IntegrationMethod::kAffine || phase_.sliding.active() || uses_history_ || closed_form_) {
    return segment_key_;
  }
  segment_key_.assign({static_cast<double>(phase_.mode), phase_.contact ? 1.0 : 0.0,
                       static_cast<double>(phase_.model_piece), static_cast<double>(phase_.reference_piece),
                       phase_.sampled ? 1.0 : 0.0});
  for (Eigen::Index i = 0; i < phase_.held_input.size(); ++i) segment_key_.push_back(phase_.held_input(i));
  for (int i = 0; i < num_switching_; ++i) {
    segment_key_.push_back(phase_.signs[static_cast<std::size_t>(i)]);
    segment_key_.push_back(phase_.watched[static_cast<std::size_t>(i)]);
  }
  return segment_key_;
}

template <int N>
int HybridRun<N>::SelectMode(double t, Copies* c, double segment_end, std::vector<int>* signs) {
  if (law_ == nullptr) return 0;
  if (uses_history_) return law_->HistoryMode(t, phase_.history);
  if (num_switching_ == 0) {
    // A sampled law with switching functions holds the mode of its last sample (TakeSample).
    if (law_->NumSwitchingFunctions() > 0) return std::max(phase_.mode, 0);
    return law_->NextMode(nullptr, phase_.mode);
  }
  const std::vector<double>& s = model_.SwitchingFunctionsAt(t, c);
  bool any_zero = false;
  for (int i = 0; i < num_switching_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    (*signs)[k] = s[k] >= 0.0 ? 1 : -1;
    any_zero = any_zero || s[k] == 0.0;
  }
  int mode = law_->NextMode(signs->data(), phase_.mode);
  if (any_zero) {
    // A function exactly at zero takes the sign it has just after t along the flow in the
    // tentative mode; the integrator would not report its crossing (zero roots at t0 are
    // inactive).
    const std::vector<double> zero(s.begin(), s.end());
    Copies ahead = *c;
    Vec a = Vec::Zero(model_.n());
    model_.ModeDerivatives(t, &ahead, mode, &a);
    const double h = std::min(1e-8 * std::max(1.0, std::abs(t)), 0.5 * (segment_end - t));
    ahead.r_q = c->r_q + h * c->r_v;
    ahead.r_v = c->r_v + h * ahead.r_a;
    ahead.q = c->q + h * c->v;
    ahead.v = c->v + h * a;
    const std::vector<double>& later = model_.SwitchingFunctionsAt(t + h, &ahead);
    for (int i = 0; i < num_switching_; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (zero[k] == 0.0 && later[k] < 0.0) (*signs)[k] = -1;
    }
    mode = law_->NextMode(signs->data(), phase_.mode);
    model_.SwitchingFunctionsAt(t, c);  // the caller's s at t again
  }
  return mode;
}

template <int N>
void HybridRun<N>::UpdateWatched() {
  for (int i = 0; i < num_switching_; ++i) {
    phase_.watched[static_cast<std::size_t>(i)] = law_->Watches(i, phase_.signs.data());
  }
}

template <int N>
void HybridRun<N>::FreezePieces() {
  const MechanicalModel& model = *problem_.model;
  phase_.model_piece = model.Piece(t_, model.NextBreakpoint(t_));
  model_.model().set_piece(phase_.model_piece);
  if (reference_ != nullptr) phase_.reference_piece = reference_->Piece(t_, reference_->NextBreakpoint(t_));
  if (law_ != nullptr) {
    phase_.law_from = std::nextafter(t_, kInf);
    phase_.law_to = std::nextafter(law_->NextBreakpoint(t_), -kInf);
  }
}

}  // namespace hytrack
