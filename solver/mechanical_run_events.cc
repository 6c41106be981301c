#include "hytrack/solver/mechanical_run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "hytrack/models/impact_law.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/event_coincidence.h"

namespace hytrack {

using Eigen::VectorXd;

void MechanicalRun::TrackRequestedInput(double t, const double* y) {
  VectorXd q, v;
  LawState(y, &q, &v);
  const VectorXd u = LawInput(t, y, Terms(t, std::move(q), std::move(v)), mode_);
  out_->u_requested_max = std::max(out_->u_requested_max, u.lpNorm<Eigen::Infinity>());
  input_.TrackContinuous(t, implementation().saturated() && Saturate(u) != u);
}

void MechanicalRun::ServeSampleAt(double t, const double* y) {
  if (input_.UpdateDueAt(t, Coincidence(t))) ApplyUpdate(t);
  if (!input_.SampleDueAt(t, Coincidence(t))) return;
  // u_k = law(t_k, r(t_k), x̃(t_k)), x̃ = x + noise, M and h at x̃; saturated; acts at t_k + d.
  VectorXd q, v, state(2 * n_);
  LawState(y, &q, &v);
  state << q, v;
  const VectorXd measured = input_.Measure(state);
  // A sampled switched law reads its mode from the measured state, as a rig would.
  VectorXd rq, rv, ra;
  Reference(t, y, &rq, &rv, &ra);
  held_mode_ = uses_history_ ? p_.law->HistoryMode(t, history_)
                             : ModeAt(t, rq, rv, measured.head(n_), measured.tail(n_), held_mode_);
  const VectorXd u = LawInput(t, y, Terms(t, measured.head(n_), measured.tail(n_)), held_mode_);
  out_->u_requested_max = std::max(out_->u_requested_max, u.lpNorm<Eigen::Infinity>());
  SampledInput::Update update;
  update.u = Saturate(u);
  update.saturated = update.u != u;
  input_.Schedule(t, update);
  if (implementation().delay == 0.0) ApplyUpdate(t);
}

void MechanicalRun::ApplyUpdate(double t) {
  held_ = input_.Apply(t).u;  // a release in contact: HandleStop, after every stop at t
}

bool MechanicalRun::Accumulates(double gamma_post, double normal_acceleration) const {
  return normal_acceleration < 0.0 && gamma_post * gamma_post / (2.0 * -normal_acceleration) < o_.zeno_height;
}

void MechanicalRun::PlantImpact(double t, double* y) {
  const VectorXd q = Plant(y, 0);
  Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
  const ImpactOutcome out = ApplyImpactLaw(model_, q, v, model_.restitution());
  v = out.v_post;
  ++j_x_;
  history_.AddPlantImpact(t);
  Event(t, EventKind::kImpact, EventCopy::kPlant, out.normal_velocity_pre);
  const double gamma_dot = NormalAcceleration(t, y);
  if (Accumulates(out.normal_velocity_post, gamma_dot)) {
    // The 1-DOF rule in the normal direction: the remaining bounces under a constant γ̇ < 0 form
    // a geometric series that ends at t∞ = t + 2γ⁺/(|γ̇|(1 − ε)), the contact's start.
    EnterContact(t, y, AccumulationTime(t, out.normal_velocity_post, gamma_dot, model_.restitution()), true);
  }
}

void MechanicalRun::LiftOff(double t, double* y) {
  contact_ = false;
  const VectorXd q = Plant(y, 0);
  Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
  Eigen::RowVectorXd W;
  model_.CalcGapJacobian(q, &W);
  if (W.dot(v) < 0.0) v = ApplyImpactLaw(model_, q, v, 0.0).v_post;
  Event(t, EventKind::kLiftOff, EventCopy::kPlant, 0.0);
}

void MechanicalRun::EnterContact(double t, double* y, double start_time, bool accumulated) {
  const VectorXd q = Plant(y, 0);
  Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
  v = ApplyImpactLaw(model_, q, v, 0.0).v_post;
  contact_ = true;
  double lambda = 0.0;
  Flow(t, y, nullptr, &lambda);
  if (lambda < 0.0) {
    contact_ = false;  // it would pull: the plant leaves at once
    return;
  }
  if (accumulated) Event(t, EventKind::kZeno, EventCopy::kPlant, start_time);
  Event(t, EventKind::kStick, EventCopy::kPlant, start_time);
}

MechanicalSample MechanicalRun::Sample(double t, const double* y) const {
  MechanicalSample s;
  s.t = t;
  s.j_r = j_r_;
  s.j_x = j_x_;
  VectorXd ra;
  Reference(t, y, &s.r_q, &s.r_v, &ra);
  s.x_q = Plant(y, 0);
  s.x_v = Plant(y, n_);
  Flow(t, y, &s.u, &s.lambda);
  s.gap = model_.CalcGap(s.x_q);
  s.contact = contact_;
  s.mode = implementation().sampled() ? held_mode_ : mode_;
  s.lyapunov = p_.law->Lyapunov(model_, t, s.r_q, s.r_v, s.x_q, s.x_v, s.mode);
  if (contact_) {
    Eigen::RowVectorXd W;
    model_.CalcGapJacobian(s.x_q, &W);
    out_->contact_gap_drift = std::max(out_->contact_gap_drift, std::fabs(s.gap));
    out_->contact_velocity_drift = std::max(out_->contact_velocity_drift, std::fabs(W.dot(s.x_v)));
  }
  return s;
}

void MechanicalRun::Event(double t, EventKind kind, EventCopy copy, double value) {
  MechanicalEvent e;
  e.t = t;
  e.kind = kind;
  e.copy = copy;
  e.j_r = j_r_;
  e.j_x = j_x_;
  e.value = value;
  out_->events.push_back(e);
  if (observer_ != nullptr) observer_->OnEvent(e);
}

void MechanicalRun::Push(MechanicalSample s) {
  // Theorem 2's V along the run: its largest rise between rows of the flow and across the
  // rows of one time (a jump or a switch), relative to V(t0): the solver's noise in V is
  // absolute (about |e|·atol), so a rise relative to a V that has converged to 1e-20 says
  // nothing.
  if (std::isnan(first_v_)) first_v_ = s.lyapunov;
  if (!std::isnan(s.lyapunov) && !std::isnan(last_v_)) {
    const double rise = (s.lyapunov - last_v_) / std::max(first_v_, std::numeric_limits<double>::min());
    double& worst = s.t == last_v_t_ ? out_->lyapunov_rise_jump : out_->lyapunov_rise_flow;
    worst = std::isnan(worst) ? rise : std::max(worst, rise);
  }
  last_v_ = s.lyapunov;
  last_v_t_ = s.t;
  if (observer_ != nullptr) {
    observer_->OnSample(s);
  } else {
    out_->samples.push_back(std::move(s));
  }
}

void MechanicalRun::ResolveMissedCrossing(const SegmentIntegrator& integrator, double t_step, double* t_new,
                                          std::vector<double>* y_new, int* found) const {
  // The plant's watched function: its gap, or λ in contact (at time t: λ depends on the law).
  double t_eval = *t_new;
  auto gap = [&](const double* y, bool reference) {
    if (reference) return model_.CalcGap(Eigen::Map<const VectorXd>(y, n_));
    if (!contact_) return model_.CalcGap(Plant(y, 0));
    double lambda = 0.0;
    Flow(t_eval, y, nullptr, &lambda);
    return lambda;
  };
  const bool plant_dip = found[2] != 0 && gap(y_new->data(), false) < 0.0;
  const bool reference_dip = found[3] != 0 && integrated_ && gap(y_new->data(), true) < 0.0;
  found[2] = found[3] = 0;
  if (!plant_dip && !reference_dip) return;
  std::vector<double> y(y_new->size());
  double best = *t_new;
  int slot = 0;
  for (const bool reference : {false, true}) {
    if (!(reference ? reference_dip : plant_dip)) continue;
    double lo = t_step, hi = *t_new;
    for (int k = 0; k < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(hi)); ++k) {
      const double mid = 0.5 * (lo + hi);
      if (!integrator.Dense(mid, y.data())) break;
      t_eval = mid;
      (gap(y.data(), reference) > 0.0 ? lo : hi) = mid;
    }
    if (hi < best) {
      best = hi;
      slot = reference ? 0 : 1;
    }
  }
  if (!integrator.Dense(best, y.data())) return;
  *t_new = best;
  *y_new = y;
  found[slot] = -1;
}

}  // namespace hytrack
