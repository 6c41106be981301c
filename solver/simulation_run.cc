#include "hytrack/solver/simulation_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/sundials_handles.h"

namespace hytrack {

SimulationRun::SimulationRun(const HybridProblem& problem, const SimulatorOptions& options,
                             ArcObserver* observer)
    : problem_(problem),
      options_(options),
      observer_(observer),
      plant_(*problem.plant),
      force_(plant_.force()),
      feedforward_(problem.feedforward.get()),
      controller_(*problem.controller),
      closed_form_(problem.closed_form_reference.get()),
      integrated_(problem.reference_source == ReferenceSource::kIntegrated),
      num_switching_(controller_.NumSwitchingFunctions()),
      uses_history_(controller_.UsesImpactHistory()),
      model_(problem, options),
      phase_(model_.phase()),
      event_set_(model_, options),
      implementation_(problem.implementation),
      input_(problem.implementation, problem.t0),
      recorder_(problem, options, model_, observer, &result_.arc),
      roots_found_(event_set_.layout().Size()) {}

int SimulationRun::RightHandSide(double t, const double* y, double* ydot, void* data) {
  return static_cast<SimulationRun*>(data)->model_.RightHandSide(t, y, ydot);
}

int SimulationRun::RootFunctions(double t, const double* y, double* g, void* data) {
  return static_cast<SimulationRun*>(data)->event_set_.Evaluate(t, y, g);
}

int SimulationRun::SideRightHandSide(double t, const double* y, int side, double* ydot, void* data) {
  SimulationRun& run = *static_cast<SimulationRun*>(data);
  try {
    State r, x, dr, dx;
    run.model_.Unpack(t, y, &r, &x);
    const SlidingSurface& sliding = run.phase_.sliding;
    run.model_.ModeDerivatives(t, r, x, side > 0 ? sliding.mode_positive : sliding.mode_negative, &dr, &dx);
    if (!dr.allFinite() || !dx.allFinite()) return -1;
    run.model_.Pack(dr, dx, ydot);
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

int SimulationRun::SurfaceFunction(double t, const double* y, double* s, void* data) {
  SimulationRun& run = *static_cast<SimulationRun*>(data);
  try {
    State r, x;
    run.model_.Unpack(t, y, &r, &x);
    *s = run.model_.SwitchingFunctions(t, r, x)[run.phase_.sliding.function];
    return std::isfinite(*s) ? 0 : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

// ---------------------------------------------------------------------------------------------
// The loop

SimulationResult SimulationRun::Run() {
  const auto start = std::chrono::steady_clock::now();
  Initialize();
  try {
    Start();
    while (!done_) Step();
  } catch (const SundialsError& e) {
    Fail(SimulationStatus::kSolverFailure, std::string(e.what()) + " at t = " + FormatShortest(t_));
  } catch (const std::exception& e) {
    Fail(SimulationStatus::kModelFailure, std::string("the model threw: ") + e.what());
  }
  Finish();
  result_.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(result_);
}

// The hybrid state at t0 and the law's first mode.
void SimulationRun::Initialize() {
  t_ = problem_.t0;
  x_ = problem_.x0;
  if (closed_form_ != nullptr) reference_interval_offset_ = closed_form_->IntervalAt(t_);
  phase_.reference_interval = reference_interval_offset_;
  r_ = integrated_ ? problem_.r0 : closed_form_->Evaluate(t_, reference_interval_offset_);
  FreezePieces();
  phase_.history.extended_reference = problem_.extended_reference.get();
  phase_.mode = -1;  // no mode yet (TrackingController::NextMode)
  phase_.mode = SelectMode(t_, r_, x_, NextStopTime(), &phase_.signs);
}

// What happens at t0 before the first segment: the first sample, a plant at rest on the
// constraint, the first rows, and jumps of copies that start in the jump set D.
void SimulationRun::Start() {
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
  if (!recorder_.GridCovers(t_)) Record(t_, r_, x_, SampleKind::kStart);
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
}

// One return of the segment's integrator: a step, a root or a stop time.
void SimulationRun::Step() {
  double tret = t_;
  const int flag = integrator_->Step(&tret, y_);
  if (flag < 0) return StepFailed(flag);
  // A step's grid rows are recorded at once; a root's only up to the event (HandleRoots),
  // which may lie before the return when it was a root the step-end check missed.
  if (flag != kStepRoot) SampleGridUpTo(tret);
  if (!model_.error().empty()) {
    // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
    // would retry with ever smaller steps: a model that threw or gave NaN ends the run.
    t_ = tret;
    model_.Unpack(t_, y_, &r_, &x_);
    return Fail(SimulationStatus::kModelFailure, model_.error());
  }
  if (++steps_ > options_.max_steps) {
    t_ = tret;
    model_.Unpack(t_, y_, &r_, &x_);
    return Fail(SimulationStatus::kSolverFailure,
                "CV_TOO_MUCH_WORK: more than SimulatorOptions::max_steps = " +
                    std::to_string(options_.max_steps) + " steps, at " + DescribeState(t_, r_, x_));
  }
  if (!implementation_.sampled()) TrackRequestedInput(tret);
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
    if (plain) model_.Unpack(t_, y_, &r_, &x_);  // after an event r_, x_ are current
    Fail(SimulationStatus::kInterrupted, "interrupted at t = " + FormatShortest(t_));
  }
}

// After a failure the integrator's output is not a solution. The last good point is the last
// step the loop accepted (t_): a step the integrator took but whose root check failed was never
// checked for events. Its state is the dense output at t_, which lies in the last step either
// way; at the start of a segment it is the initial state.
void SimulationRun::StepFailed(int flag) {
  double y_good[4];
  if (integrator_->Dense(t_, y_good)) model_.Unpack(t_, y_good, &r_, &x_);
  const std::string error = integrator_->LastError();
  const std::string detail = error.empty() ? "" : " [" + error + "]";
  if (!model_.error().empty()) {
    Fail(SimulationStatus::kModelFailure, model_.error() + " (" + ToString(options_.method) +
                                              ": " + CvodeFlagName(flag) + detail + ")");
  } else {
    Fail(SimulationStatus::kSolverFailure, "the " + ToString(options_.method) +
                                               " integrator failed with " + CvodeFlagName(flag) +
                                               detail + " at " + DescribeState(t_, r_, x_));
  }
}

// The result's totals and the last row, whatever ended the run.
void SimulationRun::Finish() {
  if (t_ > problem_.t0) result_.saturated_fraction = input_.SaturatedTime(t_) / (t_ - problem_.t0);
  if (flow_integrator_) flow_integrator_->AddStatistics(&result_.stats);
  if (sliding_series_) sliding_series_->AddStatistics(&result_.stats);
  if (sliding_integrator_) sliding_integrator_->AddStatistics(&result_.stats);
  result_.end_time = t_;
  result_.start_time = problem_.t0;
  result_.requested_end = problem_.t_end;
  result_.reference_jumps = j_r_;
  result_.plant_jumps = j_x_;
  if (!recorder_.LastRowAt(t_)) Record(t_, r_, x_, SampleKind::kEnd);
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

// Filippov's field is not affine (α is a ratio of the two rates), but under method affine it is
// built from affine fields and a quadratic surface: its series (AffineFlowIntegrator with the
// sides' fields, affine_sliding_flow.cc) carries a sliding segment like any other. A segment
// whose field is not of that kind (a user's law whose surface is not quadratic in the state) is
// integrated by CVODE Adams with the run's tolerances instead (BeginSegment).
SegmentIntegrator* SimulationRun::SlidingIntegrator() {
  if (options_.method != IntegrationMethod::kAffine) return flow_integrator_.get();
  if (!sliding_series_) {
    sliding_system_ = system_;
    sliding_system_.side_rhs = &SimulationRun::SideRightHandSide;
    sliding_system_.surface = &SimulationRun::SurfaceFunction;
    sliding_system_.sliding_stabilization = model_.sliding_stabilization();
    sliding_series_ = std::make_unique<AffineFlowIntegrator>(sliding_system_, options_);
  }
  return sliding_series_.get();
}

SegmentIntegrator* SimulationRun::CvodeSlidingIntegrator() {
  if (!sliding_integrator_) {
    SimulatorOptions adams = options_;
    adams.method = IntegrationMethod::kAdams;
    sliding_integrator_ = std::make_unique<CvodeIntegrator>(system_, adams, t_, y_, problem_.t_end);
  }
  return sliding_integrator_.get();
}

// Under method affine the reference copy follows its exact flow on a sliding segment that
// CVODE integrates, too (ReferenceFlow); on the other segments the affine integrator's own
// series carries it. Without this, CVODE's error in r (~rtol) would grow ~3.5× per period
// afterwards.
void SimulationRun::FollowExactReference() {
  model_.set_reference_flow(nullptr);
  if (options_.method != IntegrationMethod::kAffine || !integrated_ || !phase_.sliding.active() ||
      integrator_ != sliding_integrator_.get()) {
    return;
  }
  const State x = x_;
  const double t = t_;
  auto field = [this, x, t](const State& r) {
    const ModelTerms m = model_.Terms(t, r, x);
    return State(r(1), m.f_r + m.u_ff);
  };
  if (reference_flow_.Start(t_, r_, field)) model_.set_reference_flow(&reference_flow_);
}

double SimulationRun::NextStopTime() const {
  double stop = std::min(problem_.t_end, force_.NextBreakpoint(t_));
  if (feedforward_ != nullptr) stop = std::min(stop, feedforward_->NextBreakpoint(t_));
  if (!integrated_) stop = std::min(stop, closed_form_->ImpactTime(j_r_ + reference_interval_offset_));
  stop = std::min(stop, input_.NextStopTime());
  if (uses_history_) stop = std::min(stop, controller_.NextHistoryTime(t_, phase_.history));
  return stop;
}

// A root that follows a breakpoint of the force or of (14) within Coincidence is the same event
// time, as one that lands just before it already is: the integrator reports it past the stop
// (SegmentIntegrator::SetStopWindow) and HandleRoots takes the breakpoint first
// (TakeStopBeforeRoot). That saves a restart whose first step would find the root again: the
// integrated reference lands an ulp or two after (14)'s breakpoints k·T, and law (12)'s
// s_0 = r2 crosses an ulp after the apex breakpoint. Not for the horizon (a root after t_end is
// not the run's), a sample, a delayed detection or a closed-form impact: those are met at their
// own time.
double SimulationRun::StopWindow() const {
  if (implementation_.sampled() || uses_history_ || !integrated_) return 0.0;
  if (stop_time_ >= problem_.t_end - Coincidence(problem_.t_end)) return 0.0;
  return Coincidence(stop_time_);
}

// The discrete phase that selects the segment's right-hand side and root functions: the mode,
// the force's and the feedforward's pieces, a stuck plant, the held input and the switching
// functions' signs and watch flags (which slots the event set uses). Empty, so that nothing is
// kept, while sliding (Filippov's field) and for laws whose mode follows the impact history;
// and not computed for CVODE, which keeps nothing across restarts.
const std::vector<double>& SimulationRun::SegmentKey() {
  segment_key_.clear();
  if (options_.method != IntegrationMethod::kAffine || phase_.sliding.active() || uses_history_ ||
      !integrated_) {
    return segment_key_;
  }
  segment_key_.assign({static_cast<double>(phase_.mode), phase_.stuck ? 1.0 : 0.0,
                       static_cast<double>(phase_.force_piece),
                       static_cast<double>(phase_.feedforward_piece), phase_.sampled ? 1.0 : 0.0,
                       phase_.held_input});
  for (int i = 0; i < num_switching_; ++i) {
    segment_key_.push_back(phase_.signs[i]);
    segment_key_.push_back(phase_.watched[i]);
  }
  return segment_key_;
}

int SimulationRun::SelectMode(double t, const State& r, const State& x, double segment_end,
                              std::vector<int>* signs) const {
  if (uses_history_) return controller_.HistoryMode(t, phase_.history);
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
  std::vector<int>& signs = segment_signs_;
  signs = forced_signs != nullptr ? *forced_signs : phase_.signs;
  bool forced = forced_signs != nullptr;
  // Stops reached by the last return (a root may land on the stop time itself) or coinciding
  // with the current time are processed here, without an integrator step.
  bool stopped = stop_in_root_;  // a breakpoint taken with the root that ended the last segment
  stop_in_root_ = false;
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
  const int mode_before = phase_.mode;
  if (forced) {
    phase_.signs = signs;
    phase_.mode = controller_.NextMode(num_switching_ > 0 ? phase_.signs.data() : nullptr, phase_.mode);
  } else if (!phase_.sliding.active() && !phase_.sampled) {
    phase_.mode = SelectMode(t_, r_, x_, stop_time_, &phase_.signs);
  }
  if (stopped && !forced && mode_before >= 0 && phase_.mode != mode_before && !done_) {
    // A switching function that crosses exactly at a stop (law (12)'s s_0 = r2 at the apex
    // breakpoint of (14)) changes the mode here, not at a root: logged as the switch it is.
    LogEvent(EventKind::kModeSwitch, EventCopy::kNone, r_, x_, mode_before, 0.0);
    ++event_count_;
    CheckEventLimit();
  }
  if (phase_.stuck && !done_) {
    // The plant rests on the constraint while f + u ≤ 0 (2). A new mode or piece that makes
    // f + u > 0 at this stop moves the lift-off function across zero where no integrator step
    // sees it cross: the plant is released here (also by a sampled law's new held input).
    const ModelTerms m = model_.Terms(t_, r_, x_);
    if (m.f_x + model_.Control(t_, r_, x_, m) > 0.0) {
      phase_.stuck = false;
      LogEvent(EventKind::kLiftOff, EventCopy::kPlant, r_, x_, phase_.mode, t_);
    }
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

void SimulationRun::RestartIntegrator(SegmentIntegrator* integrator) {
  integrator_ = integrator;
  FollowExactReference();
  event_set_.set_integrator(nullptr);  // the restart sees every companion
  event_set_.Freeze();
  model_.Pack(r_, x_, y_);
  integrator_->SetSegmentKey(SegmentKey());
  integrator_->Restart(t_, y_, stop_time_);
  integrator_->SetStopWindow(StopWindow());
  event_set_.set_integrator(integrator_);
  event_set_.Freeze();
}

// ---------------------------------------------------------------------------------------------
// Sampled data (zero-order hold, SampledInput)

// At a stop: the update whose delay ends now takes effect first, then a sample due now is taken
// (so that with d = h the update of t_k lands at t_{k+1} before that sample's).
void SimulationRun::ServeSampleAt(double t) {
  if (input_.UpdateDueAt(t, Coincidence(t))) ApplyUpdate();
  if (done_ || !input_.SampleDueAt(t, Coincidence(t))) return;
  FreezePieces();  // the law sees f and u_ff of the interval that starts here
  TakeSample();
  if (!done_ && implementation_.delay == 0.0) ApplyUpdate();
}

// u_k = u_d(t_k, r(t_k), x̃(t_k)) with x̃ the (noisy) measured state and the mode from (12)'s
// conditions at the sample; saturated; applied at t_k + d.
void SimulationRun::TakeSample() {
  const State measured = input_.Measure(x_);
  int mode = 0;
  if (num_switching_ > 0) {
    const std::vector<double>& s = model_.SwitchingFunctions(t_, r_, measured);
    std::vector<int> signs(num_switching_);
    for (int i = 0; i < num_switching_; ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
    mode = controller_.NextMode(signs.data(), phase_.mode);
  } else if (uses_history_) {
    mode = controller_.HistoryMode(t_, phase_.history);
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
  SampledInput::Update update;
  const double applied = model_.Saturate(u);
  update.u = Eigen::VectorXd::Constant(1, applied);
  update.saturated = applied != u;
  update.mode = mode;
  input_.Schedule(t_, update);
}

void SimulationRun::ApplyUpdate() {
  const SampledInput::Update update = input_.Apply(t_);
  phase_.held_input = update.u(0);
  phase_.mode = update.mode;
  // A held input that releases a stuck plant does so in BeginSegment, after every stop at t_.
}

void SimulationRun::TrackRequestedInput(double t) {
  State r, x;
  model_.Unpack(t, y_, &r, &x);
  const ModelTerms m = model_.Terms(t, r, x);
  const double u = model_.RequestedControl(t, r, x, m);
  result_.u_requested_max = std::max(result_.u_requested_max, std::abs(u));
  input_.TrackContinuous(t, model_.Saturate(u) != u);
}

// ---------------------------------------------------------------------------------------------
// Recording

void SimulationRun::Record(double t, const State& r, const State& x, SampleKind kind) {
  recorder_.Record(t, j_r_, j_x_, r, x, kind);
}

// The grid up to t from the current segment's dense output (at the start: the initial state).
void SimulationRun::SampleGridUpTo(double t) {
  recorder_.GridUpTo(t, j_r_, j_x_, r_, x_, integrator_);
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
  recorder_.Log(e);
}

void SimulationRun::Fail(SimulationStatus status, const std::string& message) {
  done_ = true;
  result_.status = status;
  result_.message = message;
}

}  // namespace hytrack
