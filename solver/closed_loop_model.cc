#include "hytrack/solver/closed_loop_model.h"

#include <cmath>
#include <exception>
#include <sstream>

#include "hytrack/models/validation.h"

namespace hytrack {

std::string DescribeState(double t, const State& r, const State& x) {
  // Round-trip numbers: a message reads back as the values that caused it.
  return "t = " + FormatShortest(t) + ", r = (" + FormatShortest(r(0)) + ", " +
         FormatShortest(r(1)) + "), x = (" + FormatShortest(x(0)) + ", " + FormatShortest(x(1)) + ")";
}

ClosedLoopModel::ClosedLoopModel(const HybridProblem& problem, const SimulatorOptions& options)
    : force_(problem.plant->force()),
      feedforward_(problem.feedforward.get()),
      closed_form_(problem.closed_form_reference.get()),
      controller_(*problem.controller),
      integrated_(problem.reference_source == ReferenceSource::kIntegrated),
      smooth_(options.switching == SwitchingRule::kSmooth),
      num_switching_(controller_.NumSwitchingFunctions()),
      smoothing_width_(options.smoothing_width),
      sliding_stabilization_(options.sliding_stabilization),
      u_max_(problem.implementation.u_max),
      s_(num_switching_),
      s_dot_(num_switching_),
      smooth_signs_(num_switching_) {
  phase_.signs.assign(num_switching_, 1);
  phase_.watched.assign(num_switching_, 1);
  phase_.sampled = problem.implementation.sampled();
}

void ClosedLoopModel::Unpack(double t, const double* y, State* r, State* x) const {
  if (integrated_) {
    *r = reference_flow_ != nullptr ? reference_flow_->At(t) : State(y[0], y[1]);
    *x = State(y[2], y[3]);
  } else {
    *r = closed_form_->Evaluate(t, phase_.reference_interval);
    *x = State(y[0], y[1]);
  }
}

void ClosedLoopModel::Pack(const State& r, const State& x, double* y) const {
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

ModelTerms ClosedLoopModel::Terms(double t, const State& r, const State& x) const {
  ModelTerms m;
  m.f_r = force_.Value(t, r(0), r(1), phase_.force_piece);
  m.f_x = force_.Value(t, x(0), x(1), phase_.force_piece);
  m.u_ff = feedforward_ != nullptr ? feedforward_->Value(t, 0.0, 0.0, phase_.feedforward_piece)
                                   : 0.0;
  m.history = &phase_.history;
  return m;
}

const std::vector<double>& ClosedLoopModel::SwitchingFunctions(double t, const State& r,
                                                               const State& x) const {
  controller_.SwitchingFunctions(t, r, x, s_.data());
  return s_;
}

double ClosedLoopModel::SmoothControl(double t, const State& r, const State& x,
                                      const ModelTerms& m) const {
  // Σ over the sign patterns σ of Π_i w_i(σ_i) · u(ModeFromSigns(σ)), with
  // w_i(+) = ½(1 + tanh(s_i/δ)) and w_i(−) = 1 − w_i(+): the law of SwitchingRule::kSmooth.
  controller_.SwitchingFunctions(t, r, x, s_.data());
  double u = 0.0;
  for (unsigned pattern = 0; pattern < (1u << num_switching_); ++pattern) {
    double weight = 1.0;
    for (int i = 0; i < num_switching_; ++i) {
      smooth_signs_[i] = (pattern >> i) & 1u ? -1 : 1;
      const double positive = 0.5 * (1.0 + std::tanh(s_[i] / smoothing_width_));
      weight *= smooth_signs_[i] > 0 ? positive : 1.0 - positive;
    }
    if (weight == 0.0) continue;
    u += weight * controller_.Control(t, r, x, m, controller_.ModeFromSigns(smooth_signs_.data()));
  }
  return u;
}

double ClosedLoopModel::Control(double t, const State& r, const State& x,
                                const ModelTerms& m) const {
  if (phase_.sampled) return phase_.held_input;  // saturated when it was computed
  return Saturate(RequestedControl(t, r, x, m));
}

double ClosedLoopModel::RequestedControl(double t, const State& r, const State& x,
                                         const ModelTerms& m) const {
  if (smooth_ && num_switching_ > 0) return SmoothControl(t, r, x, m);
  const SlidingSurface& sliding = phase_.sliding;
  if (!sliding.active()) return controller_.Control(t, r, x, m, phase_.mode);
  SurfaceRates rates;
  double u_positive = 0.0, u_negative = 0.0;
  RatesAcross(t, r, x, sliding.function, sliding.mode_positive, sliding.mode_negative, &rates,
              &u_positive, &u_negative, &m);  // the terms the caller already has
  controller_.SwitchingFunctions(t, r, x, s_.data());
  const double alpha = SlidingWeight(s_[sliding.function], rates, sliding_stabilization_);
  return alpha * u_positive + (1.0 - alpha) * u_negative;  // Utkin's equivalent control
}

void ClosedLoopModel::Derivatives(double t, const State& r, const State& x, State* dr,
                                  State* dx) const {
  const ModelTerms m = Terms(t, r, x);
  *dr = State(r(1), m.f_r + m.u_ff);
  *dx = phase_.stuck ? State(0.0, 0.0) : State(x(1), m.f_x + Control(t, r, x, m));
}

void ClosedLoopModel::ModeDerivatives(double t, const State& r, const State& x, int mode,
                                      State* dr, State* dx) const {
  const ModelTerms m = Terms(t, r, x);
  *dr = State(r(1), m.f_r + m.u_ff);
  *dx = phase_.stuck ? State(0.0, 0.0)
                     : State(x(1), m.f_x + Saturate(controller_.Control(t, r, x, m, mode)));
}

bool ClosedLoopModel::RatesAcross(double t, const State& r, const State& x, int i,
                                  int mode_positive, int mode_negative, SurfaceRates* rates,
                                  double* u_positive, double* u_negative,
                                  const ModelTerms* terms) const {
  const ModelTerms m = terms != nullptr ? *terms : Terms(t, r, x);
  const State dr(r(1), m.f_r + m.u_ff);
  // The saturated fields: Filippov's combination of what the plant really receives.
  const double up = Saturate(controller_.Control(t, r, x, m, mode_positive));
  const double un = Saturate(controller_.Control(t, r, x, m, mode_negative));
  if (u_positive != nullptr) *u_positive = up;
  if (u_negative != nullptr) *u_negative = un;
  const State dxp = phase_.stuck ? State(0.0, 0.0) : State(x(1), m.f_x + up);
  const State dxn = phase_.stuck ? State(0.0, 0.0) : State(x(1), m.f_x + un);
  if (!controller_.SwitchingRates(t, r, x, dr, dxp, s_dot_.data())) return false;
  rates->positive = s_dot_[i];
  controller_.SwitchingRates(t, r, x, dr, dxn, s_dot_.data());
  rates->negative = s_dot_[i];
  return true;
}

SurfaceRates ClosedLoopModel::SlidingRates(double t, const State& r, const State& x) const {
  const SlidingSurface& sliding = phase_.sliding;
  SurfaceRates rates;
  RatesAcross(t, r, x, sliding.function, sliding.mode_positive, sliding.mode_negative, &rates);
  return rates;
}

int ClosedLoopModel::RightHandSide(double t, const double* q, double* dq) const {
  try {
    State r, x, dr, dx;
    Unpack(t, q, &r, &x);
    Derivatives(t, r, x, &dr, &dx);
    if (!dr.allFinite() || !dx.allFinite()) {
      error_ = "the right-hand side is not finite at " + DescribeState(t, r, x);
      return -1;
    }
    Pack(dr, dx, dq);
    return 0;
  } catch (const std::exception& e) {
    error_ = std::string("the model threw in the right-hand side: ") + e.what();
    return -1;
  }
}

}  // namespace hytrack
