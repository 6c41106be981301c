#include "hytrack/solver/mechanical_run.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/event_coincidence.h"

namespace hytrack {

using Eigen::VectorXd;

MechanicalRun::MechanicalRun(const MechanicalProblem& p, const SimulatorOptions& o, MechanicalResult* out,
                             MechanicalObserver* observer)
    : p_(p), o_(o), out_(out), observer_(observer), model_(*p.model), n_(p.model->num_dofs()),
      integrated_(p.reference_source == ReferenceSource::kIntegrated),
      affine_(o.method == IntegrationMethod::kAffine),
      input_(p.t0, p.implementation.sample_period, p.implementation.delay, p.implementation.noise_std,
             p.implementation.seed),
      held_(VectorXd::Zero(p.model->num_inputs())),
      num_switching_(p.implementation.sample_period > 0.0 ? 0 : p.law->NumSwitchingFunctions()),
      uses_history_(p.law->UsesImpactHistory()), t_(p.t0) {
  // MechanicalSimulator has checked that a reference that needs the basis is the generated one.
  if (affine_ && p_.NeedsReferenceTimeBasis()) {
    basis_ = std::make_unique<const ReferenceTimeBasis>(dynamic_cast<const PeriodicImpactingReference&>(*p_.reference));
  }
}

void MechanicalRun::Execute() {
  start_ = std::chrono::steady_clock::now();
  if (!Begin()) return;
  MakeIntegrators();
  while (t_ < p_.t_end) {
    std::vector<int> found(system_.root_directions.size(), 0);
    if (!IntegrateSegment(found.data()) || !HandleStop(found.data())) return;
    if (static_cast<long>(out_->events.size()) > o_.max_events) {
      return Finish(SimulationStatus::kEventLimit, "more than solver.max_events = " + std::to_string(o_.max_events) + " events");
    }
  }
  Finish(SimulationStatus::kReachedEnd, "");
}

void MechanicalRun::Finish(SimulationStatus status, std::string message) {
  if (integrator_owner_) integrator_owner_->AddStatistics(&out_->stats);
  if (sliding_owner_) sliding_owner_->AddStatistics(&out_->stats);
  if (t_ > p_.t0) out_->saturated_fraction = input_.SaturatedTime(t_) / (t_ - p_.t0);
  out_->status = status;
  out_->message = std::move(message);
  out_->end_time = t_;
  out_->stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

// The initial state, mode and sample, and the first rows. A plant that starts resting on the
// constraint starts in contact; one that starts on it moving into it is in the jump set and
// jumps at t0 (the integrator could not see the crossing, the gap being zero where it starts).
bool MechanicalRun::Begin() {
  y_.assign(static_cast<std::size_t>(size()), 0.0);
  if (integrated_) {
    VectorXd rq, rv;
    p_.reference->Evaluate(p_.t0, &rq, &rv);
    Eigen::Map<VectorXd>(y_.data(), n_) = rq;
    Eigen::Map<VectorXd>(y_.data() + n_, n_) = rv;
  }
  Eigen::Map<VectorXd>(y_.data() + plant_offset(), n_) = p_.q0;
  Eigen::Map<VectorXd>(y_.data() + plant_offset() + n_, n_) = p_.v0;
  SetBasis(t_, y_.data());
  FreezePiece(t_);
  try {
    // A sampled law reads its first sample at t0 (with d = 0 it acts at once), before the rest
    // check and the first row.
    StartMode(t_, y_.data());
    ServeSampleAt(t_, y_.data());
    bool starts_with_impact = false;
    Eigen::RowVectorXd W;
    model_.CalcGapJacobian(p_.q0, &W);
    if (std::fabs(model_.CalcGap(p_.q0)) <= 1e-12 && W.dot(p_.v0) < 0.0) {
      starts_with_impact = true;
    } else if (std::fabs(model_.CalcGap(p_.q0)) <= 1e-12 && W.dot(p_.v0) <= 0.0) {
      if (Accumulates(W.dot(p_.v0), NormalAcceleration(t_, y_.data()))) EnterContact(t_, y_.data(), t_, false);
    }
    Push(Sample(t_, y_.data()));
    if (starts_with_impact) {
      PlantImpact(t_, y_.data());
      SelectMode(t_, y_.data());
      Push(Sample(t_, y_.data()));
    }
  } catch (const std::exception& e) {
    Finish(SimulationStatus::kModelFailure, e.what());
    return false;
  }
  return true;
}

// The root functions (Roots) and the integrator of the run's method. Sliding motions follow
// Filippov's field, which is not affine: under method affine they are integrated by CVODE
// Adams with the run's tolerances (as 1-DOF), made when the first one begins.
void MechanicalRun::MakeIntegrators() {
  system_.size = size();
  system_.rhs = &MechanicalRun::Rhs;
  system_.roots = &MechanicalRun::Roots;
  system_.data = this;
  system_.root_directions = {-1, -1, +1, +1};  // gaps closing; λ falling to zero (lift-off); gaps' minima
  system_.root_directions.resize(static_cast<std::size_t>(4 + num_switching_), 0);  // a law's switching functions
  if (num_switching_ > 0) {
    system_.root_directions.insert(system_.root_directions.end(), {-1, -1});  // a sliding motion's exits
    system_.root_directions.resize(system_.root_directions.size() + static_cast<std::size_t>(num_switching_), +1);  // minima of σ s
  }
  if (affine_ && size() <= 4) {  // n = 1 with the integrated reference: the 1-DOF lanes
    integrator_owner_ = std::make_unique<AffineFlowIntegrator>(system_, o_);
  } else if (affine_) {
    integrator_owner_ = std::make_unique<WideAffineFlowIntegrator>(system_, o_);
  } else {
    integrator_owner_ = std::make_unique<CvodeIntegrator>(system_, o_, t_, y_.data(), p_.t_end);
  }
  integrator_ = integrator_owner_.get();
  y_new_.resize(y_.size());
  dense_.resize(y_.size());
}

// A segment ends at a root (an impact, a lift-off), a breakpoint of the reference or of the
// model (a force with pieces), the closed-form reference's next impact,
// a sample or a delayed update, or t_end.
double MechanicalRun::StopTime() const {
  double stop = std::min({p_.t_end, input_.NextStopTime(), p_.reference->NextBreakpoint(t_), p_.model->NextBreakpoint(t_)});
  if (!integrated_) stop = std::min(stop, p_.reference->ImpactTime(j_r_));
  if (basis_) stop = std::min(stop, FlightEnd());
  if (uses_history_ && !p_.implementation.sampled()) {
    stop = std::min(stop, p_.law->NextHistoryTime(t_, history_));  // a detection, a window's end
  }
  return stop;
}

// Steps the segment's integrator from t_ until a root or the stop time, recording the output
// grid on the way; `found` gets the roots.
bool MechanicalRun::IntegrateSegment(int* found) {
  int flag = kStepTaken;
  double t_new = t_;
  const double stop = StopTime();
  if (stop - t_ <= Coincidence(t_)) {
    // A stop that rounding puts just after t (k·h + d next to the reference's impact time):
    // the same time, processed without a step.
    t_ = std::max(t_, stop);
    flag = kStepStop;
  } else {
    SetBasis(t_, y_.data());
    piece_ = p_.reference->Piece(t_, stop);
    model_.set_piece(p_.model->Piece(t_, stop));
    integrator_ = integrator_owner_.get();
    exact_segment_ = affine_;
    if (sliding_.active() && affine_) {
      if (!sliding_owner_) {
        SimulatorOptions adams = o_;
        adams.method = IntegrationMethod::kAdams;
        sliding_owner_ = std::make_unique<CvodeIntegrator>(system_, adams, t_, y_.data(), p_.t_end);
      }
      integrator_ = sliding_owner_.get();
      exact_segment_ = false;
    }
    if (contact_ && exact_segment_) {
      // The exact flow keeps the contact's g_N = 0 and W v = 0 to rounding without
      // stabilisation (Flow); each restart puts the state back on the constraint, exactly for
      // the linear constraint of an affine model.
      VectorXd q, v;
      LawState(y_.data(), &q, &v);
      Eigen::Map<VectorXd>(y_.data() + plant_offset(), n_) = q;
      Eigen::Map<VectorXd>(y_.data() + plant_offset() + n_, n_) = v;
    }
    SetSwitchSigns(t_, y_.data());
    integrator_->Restart(t_, y_.data(), stop);
    out_->stats.restarts += 1;
  }
  const double dt = o_.output_dt;
  try {
    while (flag == kStepTaken) {
      if (++steps_ > o_.max_steps) {
        Finish(SimulationStatus::kSolverFailure,
               "CV_TOO_MUCH_WORK: more than solver.max_steps = " + std::to_string(o_.max_steps) + " steps");
        return false;
      }
      flag = integrator_->Step(&t_new, y_new_.data());
      if (flag < 0) {
        if (!model_error_.empty()) {
          Finish(SimulationStatus::kModelFailure, model_error_);
        } else {
          Finish(SimulationStatus::kSolverFailure, integrator_->LastError() + " at t = " + FormatShortest(t_));
        }
        return false;
      }
      if (!model_error_.empty()) {
        // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
        // would creep towards the failure with ever smaller steps: a model that threw or gave
        // NaN ends the run at the last step it accepted.
        t_ = t_new;
        y_ = y_new_;
        Push(Sample(t_, y_.data()));
        Finish(SimulationStatus::kModelFailure, model_error_);
        return false;
      }
      if (flag == kStepRoot) {
        integrator_->RootsFound(found);
        ResolveMissedCrossing(*integrator_, t_, &t_new, &y_new_, found);
        ResolveMissedSwitch(*integrator_, t_, &t_new, &y_new_, found);
        // Only an extremum that stayed on its side (the resolutions cleared its flag): the
        // segment goes on without a restart (as in 1 DOF), the integrator continuing its step
        // sequence past the return.
        if (std::all_of(found, found + system_.root_directions.size(), [](int f) { return f == 0; })) flag = kStepTaken;
      }
      for (; dt > 0.0 && p_.t0 + grid_ * dt < t_new; ++grid_) {
        const double tg = p_.t0 + grid_ * dt;
        if (integrator_->Dense(tg, dense_.data())) Push(Sample(tg, dense_.data()));
      }
      if (!p_.implementation.sampled()) TrackRequestedInput(t_new, y_new_.data());
      t_ = t_new;
      y_ = y_new_;
      if (observer_ != nullptr && !observer_->KeepGoing(t_)) {
        Push(Sample(t_, y_.data()));
        Finish(SimulationStatus::kInterrupted, "interrupted at t = " + FormatShortest(t_));
        return false;
      }
    }
  } catch (const std::exception& e) {
    Finish(SimulationStatus::kModelFailure, e.what());
    return false;
  }
  return true;
}

// What happened at t_: the closed-form reference's impact, due at the stop time (also when a
// root fell on it), and the roots; rows before and after them.
bool MechanicalRun::HandleStop(const int* found) {
  const double t = t_;
  double* y = y_.data();
  try {
    const bool reference_due = !integrated_ && t < p_.t_end && t >= p_.reference->ImpactTime(j_r_) - Coincidence(t);
    const bool jumps = reference_due || found[0] != 0 || found[1] != 0;
    if (jumps || t >= p_.t_end) Push(Sample(t, y));
    FreezePiece(t);  // the rows after the stop see the piece that starts here
    if (reference_due) {
      ++j_r_;
      history_.reference_jumps = static_cast<int>(j_r_);
      Event(t, EventKind::kImpact, EventCopy::kReference, 0.0);
    }
    if (basis_ && t >= FlightEnd() - Coincidence(t)) {  // a new flight: its basis
      ++flight_;
      SetBasis(t, y);
    }
    if (found[0] != 0) {  // the integrated reference reaches the constraint
      const VectorXd rq = Eigen::Map<const VectorXd>(y, n_);
      Eigen::Map<VectorXd> rv(y + n_, n_);
      const ImpactOutcome impact = ApplyImpactLaw(model_, rq, rv, model_.restitution());
      rv = impact.v_post;
      ++j_r_;
      history_.reference_jumps = static_cast<int>(j_r_);
      Event(t, EventKind::kImpact, EventCopy::kReference, impact.normal_velocity_pre);
      Eigen::RowVectorXd W;
      model_.CalcGapJacobian(rq, &W);
      const VectorXd a = Acceleration(model_, t, rq, rv, p_.reference->Feedforward(t, piece_), false);
      if (Accumulates(impact.normal_velocity_post, W.dot(a) + model_.CalcGapBias(rq, rv))) {
        Push(Sample(t, y));
        Finish(SimulationStatus::kReferenceViolatesAssumption1,
               "the reference's impacts accumulate at t = " + FormatShortest(t) +
                   " (its phase drifted from the closed form; use the closed form)");
        return false;
      }
    }
    if (found[1] != 0) {
      if (contact_) {
        LiftOff(t, y);
      } else {
        // An impact, unless the normal velocity is at rounding level: a grazing touch (just
        // after a lift-off, the contact's drift) changes v by (1 + ε)γ, nothing.
        Eigen::RowVectorXd W;
        model_.CalcGapJacobian(Plant(y, 0), &W);
        const VectorXd v = Plant(y, n_);
        if (W.dot(v) < -1e-12 * (1.0 + v.norm())) PlantImpact(t, y);
      }
    }
    bool switching_root = false;
    for (int i = 0; i < num_switching_ + (num_switching_ > 0 ? 2 : 0); ++i) switching_root = switching_root || found[4 + i] != 0;
    if ((jumps || switching_root) && t < p_.t_end) {
      const bool settled = jumps ? SelectMode(t, y) : HandleSwitching(t, y, found);
      if (switching_root && !jumps) Push(Sample(t, y));
      if (!settled) {
        Push(Sample(t, y));
        if (!stop_reason_.empty()) {
          Finish(SimulationStatus::kChattering, "law '" + p_.law->Name() + "': " + stop_reason_);
        } else {
          Finish(SimulationStatus::kChattering,
                 "law '" + p_.law->Name() + "': more than solver.chattering_switches = " +
                     std::to_string(o_.chattering_switches) + " mode switches within " +
                     FormatShortest(o_.chattering_window) + " s at t = " + FormatShortest(t) +
                     " (the switches accumulate: solver.chattering_switches, chattering_window)");
        }
        return false;
      }
    }
    if (jumps && t < p_.t_end) Push(Sample(t, y));
    if (t < p_.t_end) ServeSampleAt(t, y);
    if (uses_history_ && !p_.implementation.sampled() && t < p_.t_end) {
      SetMode(t, p_.law->HistoryMode(t, history_));  // a detection, a window's end
    }
    if (contact_ && t < p_.t_end) {
      // The plant stays on the constraint while λ ≥ 0. A new mode, piece or input that makes
      // the contact force pull at this stop moves λ across zero where no integrator step sees
      // it cross: the plant is released here (also by a sampled law's new held input).
      double lambda = 0.0;
      Flow(t, y, nullptr, &lambda);
      if (lambda < 0.0) {
        LiftOff(t, y);
        Push(Sample(t, y));
      }
    }
  } catch (const std::exception& e) {
    Finish(SimulationStatus::kModelFailure, e.what());
    return false;
  }
  return true;
}

}  // namespace hytrack
