#include "hytrack/solver/hybrid_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/sundials_handles.h"

namespace hytrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Root-function layout: fixed slots, unused ones masked with a constant 1.
constexpr int kRootReference = 0;  // r1, decreasing: impact of the reference (6b)
constexpr int kRootPlant = 1;      // x1, decreasing: impact of the plant (6c)
constexpr int kRootLiftOff = 2;    // f + u while stuck, increasing: lift-off
constexpr int kFirstSwitch = 3;    // controller switching functions, either direction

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

// One run of the simulator: owns the segment integrator and the hybrid state between segments.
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
        n_(integrated_ ? 4 : 2),
        num_switching_(controller_.NumSwitchingFunctions()),
        num_roots_(kFirstSwitch + num_switching_),
        s_(num_switching_),
        signs_(num_switching_, 1),
        watched_(num_switching_, 1),
        roots_found_(num_roots_) {}

  SimulationResult Run();

  // SegmentSystem callbacks.
  static int RightHandSide(double t, const double* y, double* ydot, void* data);
  static int RootFunctions(double t, const double* y, double* g, void* data);

 private:
  // Model evaluation with the segment's frozen pieces and mode.
  void Unpack(double t, const double* y, State* r, State* x) const;
  void Pack(const State& r, const State& x, double* y) const;
  ModelTerms Terms(double t, const State& r, const State& x) const;
  void Derivatives(double t, const State& r, const State& x, int mode, State* dr,
                   State* dx) const;

  void CreateIntegrator();
  void BeginSegment(const std::vector<int>* forced_signs = nullptr);
  void FreezePieces();
  int SelectMode(double t, const State& r, const State& x, double segment_end,
                 std::vector<int>* signs) const;
  void UpdateWatched();
  void HandleRoots(double t);
  void HandleStop(double t);
  void ProcessStopAt(double t);
  void ApplyImpacts(bool reference, bool plant);
  void EnterSticking(double start_time);
  bool AccumulationCriterion(double post_speed, double acceleration) const;
  void CheckEventLimit();
  void SampleGridUpTo(double t);
  void Record(double t, const State& r, const State& x, int mode, SampleKind kind);
  void LogEvent(EventKind kind, EventCopy copy, const State& r_pre, const State& x_pre,
                int mode_before, double value);
  void Fail(SimulationStatus status, const std::string& message);
  double NextStopTime() const;

  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  const Plant& plant_;
  const Force& force_;
  const Force* feedforward_;
  const TrackingController& controller_;
  const ReferenceTrajectory* closed_form_;
  const bool integrated_;
  const int n_;
  const int num_switching_;
  const int num_roots_;

  std::unique_ptr<SegmentIntegrator> integrator_;
  double y_[4] = {0.0, 0.0, 0.0, 0.0};  // the integrator's state: (r, x) or x

  // Hybrid state at the current event time; inside a segment the continuous state is in y_.
  double t_ = 0.0;
  State r_ = State::Zero();
  State x_ = State::Zero();
  int j_r_ = 0;
  int j_x_ = 0;
  int reference_interval_offset_ = 0;  // closed-form interval index at t0
  bool stuck_ = false;
  int mode_ = 0;
  int force_piece_ = 0;
  int feedforward_piece_ = 0;
  double stop_time_ = kInf;  // the current segment's stop time; +inf when none is pending
  mutable std::vector<double> s_;
  std::vector<int> signs_;
  std::vector<char> watched_;
  std::vector<int> roots_found_;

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

// F_ε of (7), with the plant frozen while it is stuck (λ = −(f + u) cancels the acceleration).
void SimulationRun::Derivatives(double t, const State& r, const State& x, int mode, State* dr,
                                State* dx) const {
  const ModelTerms m = Terms(t, r, x);
  *dr = State(r(1), m.f_r + m.u_ff);
  *dx = stuck_ ? State(0.0, 0.0) : State(x(1), m.f_x + controller_.Control(t, r, x, m, mode));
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

int SimulationRun::RootFunctions(double t, const double* q, double* g, void* data) {
  auto* run = static_cast<SimulationRun*>(data);
  try {
    State r, x;
    run->Unpack(t, q, &r, &x);
    g[kRootReference] = run->integrated_ ? r(0) : 1.0;
    g[kRootPlant] = run->stuck_ ? 1.0 : x(0);
    if (run->stuck_) {
      const ModelTerms m = run->Terms(t, r, x);
      g[kRootLiftOff] = m.f_x + run->controller_.Control(t, r, x, m, run->mode_);
    } else {
      g[kRootLiftOff] = 1.0;
    }
    if (run->num_switching_ > 0) {
      run->controller_.SwitchingFunctions(t, r, x, run->s_.data());
      // A switching function exactly at zero reports the segment's sign as ±DBL_MIN instead.
      // Integrators treat a root function that is zero where a segment starts as inactive until
      // it leaves zero, so after a switch reported at s_i = 0 exactly a crossing straight back
      // (a sliding motion on the surface) would go unseen and the run would continue in a mode
      // that contradicts the sign of s_i. ±DBL_MIN is lost in any nonzero value.
      for (int i = 0; i < run->num_switching_; ++i) {
        const double s = run->s_[i];
        g[kFirstSwitch + i] =
            !run->watched_[i] ? 1.0 : (s == 0.0 ? run->signs_[i] * std::numeric_limits<double>::min() : s);
      }
    }
    for (int i = 0; i < run->num_roots_; ++i) {
      if (!std::isfinite(g[i])) {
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
// Integrator set-up and segments

void SimulationRun::CreateIntegrator() {
  SegmentSystem system;
  system.size = n_;
  system.rhs = &SimulationRun::RightHandSide;
  system.roots = &SimulationRun::RootFunctions;
  system.data = this;
  system.root_directions.assign(num_roots_, 0);
  system.root_directions[kRootReference] = -1;
  system.root_directions[kRootPlant] = -1;
  system.root_directions[kRootLiftOff] = +1;
  Pack(r_, x_, y_);
  if (options_.method == IntegrationMethod::kAffine) {
    integrator_ = std::make_unique<AffineFlowIntegrator>(system, options_);
  } else {
    integrator_ = std::make_unique<CvodeIntegrator>(system, options_, t_, y_, problem_.t_end);
  }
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
    State dr, dx;
    Derivatives(t, r, x, mode, &dr, &dx);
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
  // Stops reached by the last return (a root may land on the stop time itself) or coinciding
  // with the current time are processed here, without an integrator step.
  while (!done_) {
    const double stop = stop_time_ - t_ <= Coincidence(t_) ? stop_time_ : NextStopTime();
    if (stop - t_ > Coincidence(t_)) break;
    t_ = std::max(t_, stop);
    stop_time_ = kInf;  // consumed
    ProcessStopAt(t_);
    forced_signs = nullptr;  // the state may have jumped: select from scratch
  }
  if (done_) return;
  stop_time_ = NextStopTime();
  FreezePieces();
  if (forced_signs != nullptr) {
    signs_ = *forced_signs;
    mode_ = num_switching_ > 0 ? controller_.ModeFromSigns(signs_.data())
                               : controller_.ModeFromSigns(nullptr);
  } else {
    mode_ = SelectMode(t_, r_, x_, stop_time_, &signs_);
  }
  UpdateWatched();

  // Every segment restarts the integrator: the state may have jumped and the right-hand side
  // changed.
  Pack(r_, x_, y_);
  integrator_->Restart(t_, y_, stop_time_);
  if (segments_++ > 0) ++result_.stats.restarts;
}

// ---------------------------------------------------------------------------------------------
// Events

bool SimulationRun::AccumulationCriterion(double post_speed, double acceleration) const {
  return acceleration < 0.0 &&
         post_speed * post_speed <= 2.0 * (-acceleration) * options_.zeno_height;
}

void SimulationRun::HandleRoots(double t) {
  integrator_->RootsFound(roots_found_.data());
  t_ = t;
  Unpack(t_, y_, &r_, &x_);
  const bool reference_impact = integrated_ && roots_found_[kRootReference] < 0;
  const bool plant_impact = !stuck_ && roots_found_[kRootPlant] < 0;
  const bool lift_off = stuck_ && roots_found_[kRootLiftOff] > 0;

  if (reference_impact || plant_impact) {
    ApplyImpacts(reference_impact, plant_impact);
    if (!done_) BeginSegment();
    return;
  }
  if (lift_off) {
    stuck_ = false;
    LogEvent(EventKind::kLiftOff, EventCopy::kPlant, r_, x_, mode_, t_);
    BeginSegment();
    return;
  }
  bool fired = false;
  std::vector<int> signs = signs_;
  if (num_switching_ > 0) {
    controller_.SwitchingFunctions(t_, r_, x_, s_.data());
    for (int i = 0; i < num_switching_; ++i) {
      const int found = roots_found_[kFirstSwitch + i];
      if (found != 0) {
        signs[i] = found > 0 ? 1 : -1;  // the sign it crossed to
        fired = true;
      } else {
        signs[i] = s_[i] >= 0.0 ? 1 : -1;
      }
    }
  }
  if (!fired) return;  // nothing this run watches changed: continue the same segment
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
  if (t_ - chatter_window_start_ > options_.chattering_window) {
    chatter_window_start_ = t_;
    chatter_count_ = 0;
  }
  if (++chatter_count_ > options_.chattering_switches) {
    std::ostringstream m;
    m << "chattering: more than " << options_.chattering_switches << " mode switches within "
      << options_.chattering_window << " s, at " << Where(t_, r_, x_);
    Fail(SimulationStatus::kChattering, m.str());
    return;
  }
  CheckEventLimit();
  if (!done_) BeginSegment(&signs);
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
    return;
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
    const double accel = m.f_x + controller_.Control(t_, r_, x_, m, mode_);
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
             " impacts and mode switches, at " + Where(t_, r_, x_));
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
  s.mode = mode;
  const ModelTerms m = Terms(t, r, x);
  s.u = controller_.Control(t, r, x, m, mode);
  s.lambda = stuck_ ? std::max(0.0, -(m.f_x + s.u)) : 0.0;  // (2)
  s.kind = kind;
  result_.arc.samples.push_back(s);
}

void SimulationRun::LogEvent(EventKind kind, EventCopy copy, const State& r_pre,
                             const State& x_pre, int mode_before, double value) {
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
    if (x_.norm() == 0.0) {  // at rest on the constraint: stuck while f + u ≤ 0 (2)
      const ModelTerms m = Terms(t_, r_, x_);
      if (m.f_x + controller_.Control(t_, r_, x_, m, mode_) <= 0.0) EnterSticking(t_);
    }
    SampleGridUpTo(t_);  // the grid row at t0 is the initial state, before any jump at t0
    if (options_.output_dt <= 0.0) Record(t_, r_, x_, mode_, SampleKind::kStart);
    CreateIntegrator();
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
      SampleGridUpTo(tret);  // the step was accepted: its dense output is valid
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
        t_ = tret;
      }
    }
  } catch (const SundialsError& e) {
    Fail(SimulationStatus::kSolverFailure, std::string(e.what()) + " at t = " + std::to_string(t_));
  } catch (const std::exception& e) {
    Fail(SimulationStatus::kModelFailure, std::string("the model threw: ") + e.what());
  }
  if (integrator_) integrator_->AddStatistics(&result_.stats);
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
  SimulationRun run(problem, options_);
  return run.Run();
}

}  // namespace hytrack
