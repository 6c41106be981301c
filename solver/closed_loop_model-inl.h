#pragma once

// (internal) ClosedLoopModel's contact, impact and switching computations: the definitions of
// the members declared in closed_loop_model.h, which includes this file.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace hytrack {

template <int N>
void ClosedLoopModel<N>::Acceleration(const Copies& c, const Vec& q, const Vec& v, const Terms& x, const Input& u, Vec* a, double* lambda) {
  if constexpr (N == 1) {
    if (plant_force_ != nullptr) {  // the plant (1): M = 1, W = 1, g_N = x1, so the steps below in scalars
      double force = u(0) - x.h(0);
      double l = 0.0;
      if (phase_.contact) {
        const double alpha = phase_.exact ? 0.0 : contact_stabilization_;
        l = (-2.0 * alpha * c.v(0) - alpha * alpha * c.q(0)) - force;
        force += l;
      }
      if (lambda != nullptr) *lambda = l;
      (*a)(0) = force;
      return;
    }
  }
  if (identity_input_) {
    force_ = u - x.h;
  } else {
    Eigen::MatrixXd& B = b_ws_;
    model_.CalcInputMatrix(q, &B);
    force_.noalias() = B * u;
    force_ -= x.h;
  }
  const Eigen::LLT<Mat>& llt = constant_mass_ ? constant_llt_ : llt_;
  double l = 0.0;
  if (phase_.contact) {
    const double alpha = phase_.exact ? 0.0 : contact_stabilization_;
    Row W;
    const Row* w = &w_;
    if (!linear_constraint_) {
      GapJacobian(c.q, &W);
      w = &W;
    }
    const double target = -2.0 * alpha * w->dot(c.v) - alpha * alpha * model_.CalcGap(c.q);
    const double bias = linear_constraint_ ? 0.0 : model_.CalcGapBias(q, v);
    double wmw = wmw_;
    if (!(linear_constraint_ && constant_mass_)) {
      contact_minv_wt_ = llt.solve(w->transpose());
      wmw = w->dot(contact_minv_wt_);
    }
    free_a_ = llt.solve(force_);
    l = (target - w->dot(free_a_) - bias) / wmw;
    force_ += w->transpose() * l;
  }
  if (lambda != nullptr) *lambda = l;
  *a = llt.solve(force_);
}

template <int N>
double ClosedLoopModel<N>::NormalAcceleration(double t, Copies* c) {
  ReferenceAcceleration(t, c);
  Terms x;
  PlantTerms(t, c->q, c->v, &x);
  Input u = Input::Zero(m_);
  Control(t, *c, c->q, c->v, x, &u);
  const bool contact = phase_.contact;
  phase_.contact = false;
  Vec a = Vec::Zero(n_);
  Acceleration(*c, c->q, c->v, x, u, &a, nullptr);
  phase_.contact = contact;
  Row W;
  GapJacobian(c->q, &W);
  return W.dot(a) + (linear_constraint_ ? 0.0 : model_.CalcGapBias(c->q, c->v));
}

template <int N>
double ClosedLoopModel<N>::ContactForce(double t, Copies* c, Input* u) {
  double lambda = 0.0;
  if (u != nullptr && u->size() != m_) u->setZero(m_);
  Derivatives(t, c, &rates_a_, &lambda, u);  // the field comes with it (FieldOfLastRates)
  return lambda;
}

template <int N>
bool ClosedLoopModel<N>::RatesAcross(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, int i,
                                     int mode_positive, int mode_negative, SurfaceRates* rates) {
  const int modes[2] = {mode_positive, mode_negative};
  double* out[2] = {&rates->positive, &rates->negative};
  bool have = true;
  for (int side = 0; side < 2; ++side) {
    LawControl(t, c, q, v, x, modes[side], &u_side_[side]);
    Saturate(&u_side_[side]);
    Acceleration(c, q, v, x, u_side_[side], &side_a_, nullptr);
    const LawInput in = MakeLawInput(t, c, q, v, x);
    have = have && law_->SwitchingRates(in, side_a_, s_dot_.data());
    *out[side] = have ? s_dot_[static_cast<std::size_t>(i)] : 0.0;
  }
  return have;
}

template <int N>
SurfaceRates ClosedLoopModel<N>::SlidingRates(double t, Copies* c) {
  ReferenceAcceleration(t, c);
  LawState(*c, &law_q_, &law_v_);
  Terms x;
  PlantTerms(t, law_q_, law_v_, &x);
  const SlidingSurface& sliding = phase_.sliding;
  SurfaceRates rates;
  RatesAcross(t, *c, law_q_, law_v_, x, sliding.function, sliding.mode_positive, sliding.mode_negative, &rates);
  return rates;
}

template <int N>
bool ClosedLoopModel<N>::SwitchingValuesAndRates(double t, Copies* c, const std::vector<double>** s, std::vector<double>* s_dot) {
  Derivatives(t, c, &rates_a_);
  const LawInput in = MakeLawInput(t, *c, law_q_, law_v_, terms_);
  if (s_dot->size() != s_.size()) s_dot->resize(s_.size());
  *s = &s_;
  return law_->SwitchingValuesAndRates(in, Eigen::Map<const Eigen::VectorXd>(rates_a_.data(), n_), s_.data(), s_dot->data());
}

template <int N>
int ClosedLoopModel<N>::FieldOfLastRates(double t, const Copies& c, const double* y, double* ydot) {
  return WriteField(t, c, rates_a_, y, ydot);
}

template <int N>
int ClosedLoopModel<N>::WriteField(double t, const Copies& c, const Vec& a, const double* y, double* ydot) {
  const int po = PlantOffset();
  if (integrated_) {
    Eigen::Map<Vec>(ydot, n_) = c.r_v;
    Eigen::Map<Vec>(ydot + n_, n_) = c.r_a;
  }
  Eigen::Map<Vec>(ydot + po, n_) = c.v;
  Eigen::Map<Vec>(ydot + po + n_, n_) = a;
  if (basis_ != nullptr) basis_->Derivative(y + BasisOffset(), ydot + BasisOffset());
  if (!a.allFinite() || (integrated_ && !c.r_a.allFinite())) return FieldNotFinite(t, c);
  return 0;
}

template <int N>
void ClosedLoopModel<N>::ThrowNotPositiveDefinite(const Vec& q) {
  throw std::runtime_error("M(q) is not positive definite at q = " + FormatVector(q));
}

template <int N>
int ClosedLoopModel<N>::FieldNotFinite(double t, const Copies& c) {
  error_ = "the right-hand side is not finite at " + Describe(t, c);
  return -1;
}

template <int N>
double ClosedLoopModel<N>::Impact(Vec* q, Vec* v, double restitution) {
  const Vec* minv_wt = &minv_wt_;
  double wmw = wmw_;
  Row W = w_;
  if (!(linear_constraint_ && constant_mass_)) {
    GapJacobian(*q, &W);
    FactorMass(*q, &contact_mass_, &contact_llt_);
    contact_minv_wt_ = contact_llt_.solve(W.transpose());
    wmw = W.dot(contact_minv_wt_);
    minv_wt = &contact_minv_wt_;
  }
  if (!(W.norm() > 1e-12) || !(wmw > 0.0) || !std::isfinite(wmw)) {
    throw std::invalid_argument("the constraint gradient W = dg_N/dq at q = " + FormatVector(*q) +
                                ". Violated constraint: W != 0 on the constraint (|W| > 1e-12).");
  }
  const double gamma = W.dot(*v);
  *v -= ((1.0 + restitution) * gamma / wmw) * *minv_wt;
  *q -= (model_.CalcGap(*q) / wmw) * *minv_wt;
  return gamma;
}

template <int N>
void ClosedLoopModel<N>::SmoothControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u) {
  // Σ over the sign patterns σ of Π_i w_i(σ_i) · u(ModeFromSigns(σ)), with
  // w_i(+) = ½(1 + tanh(s_i/δ)) and w_i(−) = 1 − w_i(+): the law of SwitchingRule::kSmooth.
  SwitchingFunctions(t, c, q, v, x);
  u->setZero(m_);
  for (unsigned pattern = 0; pattern < (1u << num_switching_); ++pattern) {
    double weight = 1.0;
    for (int i = 0; i < num_switching_; ++i) {
      smooth_signs_[static_cast<std::size_t>(i)] = (pattern >> i) & 1u ? -1 : 1;
      const double positive = 0.5 * (1.0 + std::tanh(s_[static_cast<std::size_t>(i)] / smoothing_width_));
      weight *= smooth_signs_[static_cast<std::size_t>(i)] > 0 ? positive : 1.0 - positive;
    }
    if (weight == 0.0) continue;
    LawControl(t, c, q, v, x, law_->ModeFromSigns(smooth_signs_.data()), &u_blend_);
    *u += weight * u_blend_;
  }
}
template <int N>
void ClosedLoopModel<N>::UnpackReference(double t, const double* y, Copies* c) {
  if (!has_reference_) {
    c->r_q = c->r_v = c->r_a = nan_;
    return;
  }
  if (integrated_) {
    if (reference_flow_ != nullptr) {
      const Eigen::VectorXd r = reference_flow_->At(t);
      c->r_q = r.head(n_);
      c->r_v = r.tail(n_);
    } else {
      c->r_q = Eigen::Map<const Vec>(y, n_);
      c->r_v = Eigen::Map<const Vec>(y + n_, n_);
    }
    c->uff_from_basis = basis_ != nullptr;
    if (c->uff_from_basis) {
      // u_ff = M(ρ) ρ̈ + h(t, ρ, ρ̇) of the flight ρ the basis carries (the reference's own
      // definition of its feedforward, PeriodicImpactingReference::Feedforward).
      basis_->Evaluate(y + BasisOffset(), &q_ws_, &v_ws_, &a_ws_);
      model_.CalcMassMatrix(q_ws_, &basis_mass_);
      model_.CalcBiasTerm(t, q_ws_, v_ws_, &uff_ws_);
      c->r_uff = basis_mass_ * a_ws_ + uff_ws_;
    }
  } else if (basis_ != nullptr) {
    basis_->Evaluate(y + BasisOffset(), &q_ws_, &v_ws_, &a_ws_);
    c->r_q = q_ws_;
    c->r_v = v_ws_;
    c->r_a = a_ws_;
  } else {
    const bool from_model = reference_->AccelerationFromTheModel();
    reference_->EvaluateOnFlight(t, phase_.flight, phase_.reference_piece, &q_ws_, &v_ws_, from_model ? nullptr : &a_ws_);
    c->r_q = q_ws_;
    c->r_v = v_ws_;
    if (!from_model) c->r_a = a_ws_;
  }
}

template <int N>
void ClosedLoopModel<N>::ReferenceAcceleration(double t, Copies* c) {
  if (!has_reference_) return;
  if (!integrated_ && (basis_ != nullptr || !reference_->AccelerationFromTheModel())) return;  // Unpack set it
  if (c->uff_from_basis) {
    uff_ws_ = c->r_uff;
  } else {
    reference_->CalcFeedforward(t, phase_.reference_piece, &uff_ws_);
  }
  if (plant_force_ != nullptr) {  // the 1-DOF plant (1): r̈ = u_ff + f(t, r) on the segment's piece
    c->r_a(0) = uff_ws_(0) + plant_force_->Value(t, c->r_q(0), c->r_v(0), phase_.model_piece);
    return;
  }
  model_.CalcBiasTerm(t, c->r_q, c->r_v, &h_ws_);
  force_ = Eigen::Map<const Vec>(uff_ws_.data(), n_) - Eigen::Map<const Vec>(h_ws_.data(), n_);
  if (constant_mass_) {
    c->r_a = constant_llt_.solve(force_);
  } else {
    FactorMass(c->r_q, &reference_mass_, &reference_llt_);
    c->r_a = reference_llt_.solve(force_);
  }
}

template <int N>
void ClosedLoopModel<N>::LawState(const Copies& c, Vec* q, Vec* v) {
  *q = c.q;
  *v = c.v;
  if (!phase_.contact) return;
  if constexpr (N == 1) {
    if (plant_force_ != nullptr) {  // the plant (1): the projection below with M = 1, W = 1, g_N = x1
      (*v)(0) -= c.v(0);
      (*q)(0) -= c.q(0);
      return;
    }
  }
  const Vec* minv_wt = &minv_wt_;
  double wmw = wmw_;
  if (!(linear_constraint_ && constant_mass_)) {
    Row W;
    GapJacobian(c.q, &W);
    FactorMass(c.q, &contact_mass_, &contact_llt_);
    contact_minv_wt_ = contact_llt_.solve(W.transpose());
    wmw = W.dot(contact_minv_wt_);
    minv_wt = &contact_minv_wt_;
    if (!(wmw > 0.0)) return;  // the flow reports such a model
    *v -= (W.dot(c.v) / wmw) * contact_minv_wt_;
  } else {
    *v -= (w_.dot(c.v) / wmw) * minv_wt_;
  }
  *q -= (model_.CalcGap(c.q) / wmw) * *minv_wt;
}

template <int N>
void ClosedLoopModel<N>::LawControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, int mode, Input* u) {
  if (law_ == nullptr) {
    u->setZero(m_);
    return;
  }
  const LawInput in = MakeLawInput(t, c, q, v, x);
  law_->Control(in, mode, *u);
  if (!u->allFinite()) ThrowNotFinite(t, c, q, v, x, *u);
}

template <int N>
void ClosedLoopModel<N>::ThrowNotFinite(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, const Input& u) const {
  // Name what is not finite: the model's terms or the reference's, else the law itself.
  const std::string at = " at t = " + FormatShortest(t) + ", q = " + FormatVector(q) + ", v = " + FormatVector(v);
  if (!x.h.allFinite() || !x.M->allFinite()) {
    throw std::runtime_error("the model's M(q), h(t, q, v) is not finite" + at + " (h = " + FormatVector(x.h) + ")");
  }
  if (has_reference_ && (!c.r_q.allFinite() || !c.r_v.allFinite() || !c.r_a.allFinite())) {
    throw std::runtime_error("the reference is not finite" + at + " (r_q = " + FormatVector(c.r_q) +
                             ", r_v = " + FormatVector(c.r_v) + ", r_a = " + FormatVector(c.r_a) + ")");
  }
  throw std::runtime_error("law '" + law_->Name() + "' returned u = " + FormatVector(u) + at);
}

template <int N>
void ClosedLoopModel<N>::SlidingControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u) {
  const SlidingSurface& sliding = phase_.sliding;
  SurfaceRates rates;
  RatesAcross(t, c, q, v, x, sliding.function, sliding.mode_positive, sliding.mode_negative, &rates);
  SwitchingFunctions(t, c, q, v, x);
  const double alpha = SlidingWeight(s_[static_cast<std::size_t>(sliding.function)], rates, sliding_stabilization_);
  *u = alpha * u_side_[0] + (1.0 - alpha) * u_side_[1];  // Utkin's equivalent control
}

template <int N>
void ClosedLoopModel<N>::ModeDerivatives(double t, Copies* c, int mode, Vec* a) {
  ReferenceAcceleration(t, c);
  LawState(*c, &law_q_, &law_v_);
  Terms x;
  PlantTerms(t, law_q_, law_v_, &x);
  Input u = Input::Zero(m_);
  LawControl(t, *c, law_q_, law_v_, x, mode, &u);
  Saturate(&u);
  Acceleration(*c, law_q_, law_v_, x, u, a, nullptr);
}

template <int N>
double ClosedLoopModel<N>::Lyapunov(double t, Copies* c, int mode) {
  if (law_ == nullptr) return std::numeric_limits<double>::quiet_NaN();
  ReferenceAcceleration(t, c);
  LawState(*c, &law_q_, &law_v_);
  Terms x;
  PlantTerms(t, law_q_, law_v_, &x);
  return law_->Lyapunov(MakeLawInput(t, *c, law_q_, law_v_, x), mode);
}

}  // namespace hytrack
