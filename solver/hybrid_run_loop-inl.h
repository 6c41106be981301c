#pragma once

/// @file
/// (internal) HybridRun: the loop and its segments.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/hybrid_run.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/sundials_handles.h"

namespace hytrack {

template <int N>
HybridRun<N>::HybridRun(const HybridProblem& problem, const SimulatorOptions& options, ArcObserver* observer)
    : problem_(problem),
      options_(options),
      observer_(observer),
      law_(problem.law.get()),
      reference_(problem.reference.get()),
      integrated_(problem.reference && problem.reference_source == ReferenceSource::kIntegrated),
      closed_form_(problem.reference && problem.reference_source == ReferenceSource::kClosedForm),
      num_switching_(law_ != nullptr && !problem.implementation.sampled() ? law_->NumSwitchingFunctions() : 0),
      uses_history_(law_ != nullptr && law_->UsesImpactHistory()),
      restitution_(problem.model->restitution()),
      basis_(options.method == IntegrationMethod::kAffine && problem.NeedsReferenceTimeBasis()
                 ? std::make_unique<const ReferenceTimeBasis>(
                       dynamic_cast<const PeriodicImpactingReference&>(*problem.reference))
                 : nullptr),
      model_(problem, options, basis_.get()),
      phase_(model_.phase()),
      event_set_(model_, options),
      input_(problem.implementation, problem.t0),
      recorder_(problem, options, model_, observer, &result_),
      y_(static_cast<std::size_t>(model_.Size()), 0.0),
      ahead_(static_cast<std::size_t>(num_switching_)),
      f_old_(y_.size()),
      f_new_(y_.size()),
      roots_found_(static_cast<std::size_t>(event_set_.layout().Size())) {}

template <int N>
int HybridRun<N>::RightHandSide(double t, const double* y, double* ydot, void* data) {
  return static_cast<HybridRun*>(data)->model_.RightHandSide(t, y, ydot);
}

template <int N>
int HybridRun<N>::RootFunctions(double t, const double* y, double* g, void* data) {
  return static_cast<HybridRun*>(data)->event_set_.Evaluate(t, y, g);
}

template <int N>
int HybridRun<N>::SideRightHandSide(double t, const double* y, int side, double* ydot, void* data) {
  HybridRun& run = *static_cast<HybridRun*>(data);
  try {
    Model& m = run.model_;
    Copies& c = run.side_;
    m.Unpack(t, y, &c);
    const SlidingSurface& sliding = run.phase_.sliding;
    Vec a = Vec::Zero(m.n());
    m.ModeDerivatives(t, &c, side > 0 ? sliding.mode_positive : sliding.mode_negative, &a);
    if (!a.allFinite() || (m.integrated() && !c.r_a.allFinite())) return -1;
    const int po = m.PlantOffset(), n = m.n();
    if (m.integrated()) {
      Eigen::Map<Vec>(ydot, n) = c.r_v;
      Eigen::Map<Vec>(ydot + n, n) = c.r_a;
    }
    Eigen::Map<Vec>(ydot + po, n) = c.v;
    Eigen::Map<Vec>(ydot + po + n, n) = a;
    if (m.basis() != nullptr) m.basis()->Derivative(y + m.BasisOffset(), ydot + m.BasisOffset());
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

template <int N>
int HybridRun<N>::SurfaceFunction(double t, const double* y, double* s, void* data) {
  HybridRun& run = *static_cast<HybridRun*>(data);
  try {
    run.model_.Unpack(t, y, &run.side_);
    *s = run.model_.SwitchingFunctionsAt(t, &run.side_)[static_cast<std::size_t>(run.phase_.sliding.function)];
    return std::isfinite(*s) ? 0 : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

// ---------------------------------------------------------------------------------------------
// The loop

template <int N>
SimulationResult HybridRun<N>::Run() {
  const auto start = std::chrono::steady_clock::now();
  try {
    Initialize();
    Start();
    while (!done_) Step();
  } catch (const SundialsError& e) {
    Fail(SimulationStatus::kSolverFailure, std::string(e.what()) + " at t = " + FormatShortest(t_));
  } catch (const std::exception& e) {
    Fail(SimulationStatus::kModelFailure, std::string("the model threw: ") + e.what());
  }
  Finish();
  result_.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(result_);
}

template <int N>
void HybridRun<N>::Unpack() {
  model_.Unpack(t_, y_.data(), &c_);
}

template <int N>
void HybridRun<N>::SetBasis() {
  if (basis_) basis_->Set(t_, basis_flight_, y_.data() + model_.BasisOffset());
}

// The hybrid state at t0 and the law's first mode.
template <int N>
void HybridRun<N>::Initialize() {
  t_ = problem_.t0;
  const int n = model_.n();
  if (reference_ != nullptr && reference_->HasClosedForm()) flight_offset_ = reference_->FlightAt(t_);
  phase_.flight = flight_offset_;
  basis_flight_ = flight_offset_;
  if (integrated_) {
    if (problem_.r_q0.size() == n) {
      c_.r_q = problem_.r_q0;
      c_.r_v = problem_.r_v0;
    } else {
      Eigen::VectorXd q, v;
      reference_->Evaluate(t_, &q, &v);
      c_.r_q = q;
      c_.r_v = v;
    }
  }
  c_.q = problem_.q0;
  c_.v = problem_.v0;
  model_.Pack(c_, y_.data());
  SetBasis();
  phase_.history.extended_reference = problem_.extended_reference.get();
  FreezePieces();
  Unpack();
  phase_.mode = -1;  // no mode yet (TrackingLaw::NextMode)
  phase_.mode = SelectMode(t_, &c_, NextStopTime(), &phase_.signs);
}

// Whether a copy at q is on the constraint (to rounding: |g_N| ≤ 1e-12).
template <int N>
bool HybridRun<N>::OnConstraint(const Vec& q) const {
  return std::fabs(model_.Gap(q)) <= 1e-12;
}

// What happens at t0 before the first segment: the first sample, a plant at rest on the
// constraint, the first rows, and jumps of copies that start in the jump set D.
template <int N>
void HybridRun<N>::Start() {
  if (num_switching_ > 0) {
    std::vector<double> rates;
    const std::vector<double>* s = nullptr;
    has_rates_ = model_.SwitchingValuesAndRates(t_, &c_, &s, &rates);
  }
  // A sampled law reads its first sample at t0 (with d = 0 it acts at once), before the rest
  // check and the first row.
  if (problem_.implementation.sampled()) ServeSampleAt(t_);
  const double gamma = model_.NormalVelocity(c_.q, c_.v);
  const bool on_constraint = OnConstraint(c_.q);
  if (!done_ && on_constraint && gamma == 0.0 && model_.NormalAcceleration(t_, &c_) <= 0.0) {
    EnterContact(t_, false);  // at rest on the constraint, pressed onto it: persistent contact (2)
  }
  SampleGridUpTo(t_);  // the grid row at t0 is the initial state, before any jump at t0
  if (!recorder_.GridCovers(t_)) Record(t_, SampleKind::kStart);
  CreateIntegrators();
  const double gamma_r = integrated_ ? model_.NormalVelocity(c_.r_q, c_.r_v) : 1.0;
  const bool reference_on = integrated_ && OnConstraint(c_.r_q);
  const bool reference_in_d = reference_on && gamma_r < 0.0;
  const bool plant_in_d = !phase_.contact && on_constraint && gamma < 0.0;
  if (reference_on && gamma_r == 0.0) {
    Fail(SimulationStatus::kReferenceViolatesAssumption1,
         "the reference starts at rest on the constraint (Assumption 1): " + DescribeNow());
  } else if (reference_in_d || plant_in_d) {
    ApplyImpacts(reference_in_d, plant_in_d);
  }
  if (!done_) BeginSegment();
}

// One return of the segment's integrator: a step, a root or a stop time.
template <int N>
void HybridRun<N>::Step() {
  double tret = t_;
  const int flag = integrator_->Step(&tret, y_.data());
  if (flag < 0) return StepFailed(flag);
  // A step's grid rows are recorded at once; a root's only up to the event (HandleRoots),
  // which may lie before the return when it was a root the step-end check missed.
  if (flag != kStepRoot) SampleGridUpTo(tret);
  if (!model_.error().empty()) {
    // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
    // would retry with ever smaller steps: a model that threw or gave NaN ends the run.
    t_ = tret;
    Unpack();
    return Fail(SimulationStatus::kModelFailure, model_.error());
  }
  if (++steps_ > options_.max_steps) {
    t_ = tret;
    Unpack();
    return Fail(SimulationStatus::kSolverFailure, "CV_TOO_MUCH_WORK: more than SimulatorOptions::max_steps = " +
                                                      std::to_string(options_.max_steps) + " steps, at " + DescribeNow());
  }
  if (!problem_.implementation.sampled()) TrackRequestedInput(tret);
  const bool plain = flag != kStepRoot && flag != kStepStop;
  if (flag == kStepRoot) {
    HandleRoots(tret);
    // A root in the stop window whose handling went on in the same segment: the pieces changed
    // at the breakpoint it took with it, so a segment begins.
    if (!done_ && stop_in_root_) BeginSegment();
  } else if (flag == kStepStop) {
    HandleStop(tret);
  } else {
    t_ = last_return_ = tret;
  }
  // After every step, also one that ended at an event (a sampled law's every step does).
  if (!done_ && observer_ != nullptr && !observer_->KeepGoing(t_)) {
    if (plain) Unpack();  // after an event c_ is current
    Fail(SimulationStatus::kInterrupted, "interrupted at t = " + FormatShortest(t_));
  }
}

// After a failure the integrator's output is not a solution. The last good point is the last
// step the loop accepted (t_): a step the integrator took but whose root check failed was never
// checked for events. Its state is the dense output at t_, which lies in the last step either
// way; at the start of a segment it is the initial state.
template <int N>
void HybridRun<N>::StepFailed(int flag) {
  std::vector<double> y_good(y_.size());
  if (integrator_->Dense(t_, y_good.data())) model_.Unpack(t_, y_good.data(), &c_);
  const std::string error = integrator_->LastError();
  const std::string detail = error.empty() ? "" : " [" + error + "]";
  if (!model_.error().empty()) {
    Fail(SimulationStatus::kModelFailure,
         model_.error() + " (" + ToString(options_.method) + ": " + CvodeFlagName(flag) + detail + ")");
  } else {
    Fail(SimulationStatus::kSolverFailure, "the " + ToString(options_.method) + " integrator failed with " +
                                               CvodeFlagName(flag) + detail + " at " + DescribeNow());
  }
}

// The result's totals and the last row, whatever ended the run.
template <int N>
void HybridRun<N>::Finish() {
  if (t_ > problem_.t0) result_.saturated_fraction = input_.SaturatedTime(t_) / (t_ - problem_.t0);
  if (flow_integrator_) flow_integrator_->AddStatistics(&result_.stats);
  if (sliding_series_) sliding_series_->AddStatistics(&result_.stats);
  if (sliding_integrator_) sliding_integrator_->AddStatistics(&result_.stats);
  result_.end_time = t_;
  result_.start_time = problem_.t0;
  result_.requested_end = problem_.t_end;
  result_.reference_jumps = j_r_;
  result_.plant_jumps = j_x_;
  if (!recorder_.LastRowAt(t_)) {
    try {
      Record(t_, SampleKind::kEnd);
    } catch (const std::exception&) {
      // The state that failed is already in the message; the rows so far are kept.
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Integrators and segments

template <int N>
void HybridRun<N>::CreateIntegrators() {
  system_.size = model_.Size();
  system_.rhs = &HybridRun::RightHandSide;
  system_.roots = &HybridRun::RootFunctions;
  system_.data = this;
  event_set_.Describe(&system_);
  model_.Pack(c_, y_.data());
  SetBasis();
  if (options_.method == IntegrationMethod::kAffine) {
    if (system_.size <= 4) {
      flow_integrator_ = std::make_unique<AffineFlowIntegrator>(system_, options_);
    } else {
      flow_integrator_ = std::make_unique<WideAffineFlowIntegrator>(system_, options_);
    }
  } else {
    flow_integrator_ = std::make_unique<CvodeIntegrator>(system_, options_, t_, y_.data(), problem_.t_end);
  }
  integrator_ = flow_integrator_.get();
  event_set_.set_integrator(integrator_);
}

template <int N>
void HybridRun<N>::BeginSegment(const std::vector<int>* forced_signs) {
  std::vector<int>& signs = segment_signs_;
  signs = forced_signs != nullptr ? *forced_signs : phase_.signs;
  bool forced = forced_signs != nullptr;
  // Stops reached by the last return (a root may land on the stop time itself) or coinciding
  // with the current time are processed here, without an integrator step.
  bool stopped = stop_in_root_;  // a breakpoint taken with the root that ended the last segment
  stop_in_root_ = false;
  double stop = kInf;
  while (!done_) {
    stop = stop_time_ - t_ <= Coincidence(t_) ? stop_time_ : NextStopTime();
    if (stop - t_ > Coincidence(t_)) break;
    t_ = std::max(t_, stop);
    stop_time_ = kInf;  // consumed
    ProcessStopAt(t_);
    forced = false;  // the state may have jumped: select from scratch
    stopped = true;
  }
  if (done_) return;
  stop_time_ = stop;  // the loop leaves on NextStopTime() at t_
  FreezePieces();
  if (phase_.sliding.active() && stopped) {
    // A breakpoint changed the fields: slide on while the surface still attracts, else leave
    // into the side F₊ points to (ṡ₊ ≥ 0: the positive side; so a repelling surface is left
    // into the positive side, where (12) puts its ties).
    const SurfaceRates rates = model_.SlidingRates(t_, &c_);
    if (ClassifySurface(rates) != SurfaceKind::kAttractive) {
      const int i = phase_.sliding.function;
      EndSliding("breakpoint", rates);
      SelectMode(t_, &c_, stop_time_, &signs);
      signs[static_cast<std::size_t>(i)] = rates.positive >= 0.0 ? 1 : -1;
      forced = true;
    }
  }
  const int mode_before = phase_.mode;
  if (stopped) stop_signs_ = phase_.signs;  // for the value of a switch at the stop
  if (forced) {
    phase_.signs = signs;
    phase_.mode = law_ != nullptr ? law_->NextMode(num_switching_ > 0 ? phase_.signs.data() : nullptr, phase_.mode) : 0;
  } else if (!phase_.sliding.active() && !phase_.sampled) {
    phase_.mode = SelectMode(t_, &c_, stop_time_, &phase_.signs);
  }
  if (stopped && !forced && mode_before >= 0 && phase_.mode != mode_before && !done_) {
    // A switching function that crosses exactly at a stop (law (12)'s s_0 = r2 at the apex
    // breakpoint of (14)) changes the mode here, not at a root: logged as the switch it is.
    LogEvent(EventKind::kModeSwitch, EventCopy::kNone, c_, mode_before, internal::FirstChangedSign(stop_signs_, phase_.signs));
    ++event_count_;
    CheckEventLimit();
  }
  if (phase_.contact && !done_ && model_.ContactForce(t_, &c_) < 0.0) {
    // The plant stays on the constraint while λ ≥ 0. A new mode or piece that makes the contact
    // force pull at this stop moves λ across zero where no integrator step sees it cross: the
    // plant is released here (also by a sampled law's new held input).
    LiftOff();
  }
  UpdateWatched();

  // Every segment restarts the integrator: the state may have jumped and the right-hand side
  // changed.
  RestartIntegrator(phase_.sliding.active() ? SlidingIntegrator() : flow_integrator_.get());
  if (integrator_ == sliding_series_.get() && !sliding_series_->Ready()) {
    RestartIntegrator(CvodeSlidingIntegrator());  // a sliding field the series cannot carry
  }
  last_return_ = t_;
  if (segments_++ > 0) ++result_.stats.restarts;
}

template <int N>
void HybridRun<N>::RestartIntegrator(SegmentIntegrator* integrator) {
  integrator_ = integrator;
  phase_.exact = options_.method == IntegrationMethod::kAffine && integrator_ != sliding_integrator_.get();
  if (phase_.contact && phase_.exact) {
    // The exact flow keeps the contact's g_N = 0 and W v = 0 to rounding without stabilisation;
    // each restart puts the state back on the constraint, exactly for the linear constraint of
    // an affine model.
    Vec q = c_.q, v = c_.v;
    model_.LawState(c_, &q, &v);
    c_.q = q;
    c_.v = v;
  }
  FollowExactReference();
  event_set_.set_integrator(nullptr);  // the restart sees every companion
  event_set_.Freeze();
  model_.Pack(c_, y_.data());
  SetBasis();
  integrator_->SetSegmentKey(SegmentKey());
  integrator_->Restart(t_, y_.data(), stop_time_);
  integrator_->SetStopWindow(StopWindow());
  event_set_.set_integrator(integrator_);
  event_set_.Freeze();
}

}  // namespace hytrack
