#include "hytrack/solver/mechanical_run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

using Eigen::VectorXd;

void MechanicalRun::Reference(double t, const double* y, VectorXd* q, VectorXd* v, VectorXd* a) const {
  if (integrated_) {
    *q = Eigen::Map<const VectorXd>(y, n_);
    *v = Eigen::Map<const VectorXd>(y + n_, n_);
    Acceleration(model_, t, *q, *v, Feedforward(t, y), false, nullptr, &reference_workspace_, a);
  } else if (basis_) {
    basis_->Evaluate(y + basis_offset(), q, v, a);
  } else {
    const bool from_model = p_.reference->AccelerationFromTheModel();
    p_.reference->EvaluateOnFlight(t, j_r_, piece_, q, v, from_model ? nullptr : a);
    if (from_model) Acceleration(model_, t, *q, *v, Feedforward(t, y), false, nullptr, &reference_workspace_, a);
  }
}

VectorXd MechanicalRun::Feedforward(double t, const double* y) const {
  if (!basis_) return p_.reference->Feedforward(t, piece_);
  VectorXd q, v, a;
  basis_->Evaluate(y + basis_offset(), &q, &v, &a);
  Eigen::MatrixXd M;
  VectorXd h;
  model_.CalcMassMatrix(q, &M);
  model_.CalcBiasTerm(t, q, v, &h);
  return M * a + h;
}

void MechanicalRun::LawState(const double* y, VectorXd* q, VectorXd* v) const {
  *q = Eigen::Map<const VectorXd>(y + plant_offset(), n_);
  *v = Eigen::Map<const VectorXd>(y + plant_offset() + n_, n_);
  if (!contact_) return;
  ContactWorkspace& ws = contact_workspace_;
  model_.CalcMassMatrix(*q, &ws.M);
  Eigen::LLT<Eigen::MatrixXd>& llt = ws.llt;
  llt.compute(ws.M);
  Eigen::RowVectorXd& W = ws.W;
  model_.CalcGapJacobian(*q, &W);
  VectorXd& minv_wt = ws.minv_wt;
  minv_wt = llt.solve(W.transpose());
  const double wmw = W.dot(minv_wt);
  if (llt.info() != Eigen::Success || !(wmw > 0.0)) return;  // the flow reports such a model
  const double gap = model_.CalcGap(*q), normal_velocity = W.dot(*v);
  *q -= (gap / wmw) * minv_wt;
  *v -= (normal_velocity / wmw) * minv_wt;
}

VectorXd MechanicalRun::Flow(double t, const double* y, VectorXd* u_out, double* lambda,
                             const ReferenceAt* reference) const {
  // In the flow's workspace (the right-hand side's and the root functions' hot path): M, h,
  // the factor, B and the force keep their storage from call to call.
  PlantTerms& x = flow_workspace_.x;
  LawState(y, &x.q, &x.v);
  model_.CalcMassMatrix(x.q, &x.M);
  model_.CalcBiasTerm(t, x.q, x.v, &x.h);
  x.history = &history_;
  const VectorXd u = implementation().sampled() ? held_
                     : sliding_.active()       ? SlidingInput(t, y, x, nullptr)
                                               : Saturate(LawInput(t, y, x, mode_, reference));
  Eigen::LLT<Eigen::MatrixXd>& llt = flow_workspace_.llt;
  llt.compute(x.M);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("M(q) is not positive definite at q = " + FormatVector(x.q) + ", t = " + FormatShortest(t));
  }
  Eigen::MatrixXd& B = flow_workspace_.B;
  model_.CalcInputMatrix(x.q, &B);
  VectorXd& force = flow_workspace_.force;
  force = B * u - x.h;
  double l = 0.0;
  if (contact_) {
    // The stabilisation acts on y's drift (x holds the state on the constraint).
    const Eigen::Map<const VectorXd> q(y + plant_offset(), n_), v(y + plant_offset() + n_, n_);
    Eigen::RowVectorXd W;
    model_.CalcGapJacobian(q, &W);
    // Under the exact flow g_N and γ are invariants of the contact's field (an affine model has
    // a constant M and a linear constraint, Ẇ = 0): nothing to stabilise, and α would bound
    // its steps by 1/(2‖A‖) ≈ 1/(2α²). The restarts project the state instead.
    const double a = exact_segment_ ? 0.0 : p_.contact_stabilization;
    const double target = -2.0 * a * W.dot(v) - a * a * model_.CalcGap(q);
    l = (target - W.dot(llt.solve(force)) - model_.CalcGapBias(x.q, x.v)) / W.dot(llt.solve(W.transpose()));
    force += W.transpose() * l;
  }
  if (lambda != nullptr) *lambda = l;
  if (u_out != nullptr) *u_out = u;
  return llt.solve(force);
}

PlantTerms MechanicalRun::Terms(double t, VectorXd q, VectorXd v) const {
  PlantTerms x;
  x.q = std::move(q);
  x.v = std::move(v);
  model_.CalcMassMatrix(x.q, &x.M);
  model_.CalcBiasTerm(t, x.q, x.v, &x.h);
  x.history = &history_;
  return x;
}

VectorXd MechanicalRun::LawInput(double t, const double* y, const PlantTerms& x, int mode,
                                 const ReferenceAt* reference) const {
  ReferenceAt own;
  if (reference == nullptr) {
    Reference(t, y, &own.q, &own.v, &own.a);
    reference = &own;
  }
  const VectorXd u = p_.law->ControlInMode(model_, t, reference->q, reference->v, reference->a, x, mode);
  if (!u.allFinite()) {
    throw std::runtime_error("law '" + p_.law->Name() + "' returned u = " + FormatVector(u) + " at t = " + FormatShortest(t));
  }
  return u;
}

VectorXd MechanicalRun::Saturate(VectorXd u) const {
  if (!implementation().saturated()) return u;
  return u.cwiseMax(-implementation().u_max).cwiseMin(implementation().u_max);
}

double MechanicalRun::NormalAcceleration(double t, const double* y) const {
  const VectorXd q = Plant(y, 0), v = Plant(y, n_);
  Eigen::RowVectorXd W;
  model_.CalcGapJacobian(q, &W);
  return W.dot(Flow(t, y, nullptr, nullptr)) + model_.CalcGapBias(q, v);
}

double MechanicalRun::ContactForceRate(double t, const double* y) const {
  const int m = size();
  std::vector<double> ydot(static_cast<std::size_t>(m)), plus(ydot.size()), minus(ydot.size());
  if (Rhs(t, y, ydot.data(), const_cast<MechanicalRun*>(this)) != 0) throw std::runtime_error(model_error_);
  const double h = 1e-7 * std::max(1.0, std::abs(t));
  for (int i = 0; i < m; ++i) {
    plus[static_cast<std::size_t>(i)] = y[i] + h * ydot[static_cast<std::size_t>(i)];
    minus[static_cast<std::size_t>(i)] = y[i] - h * ydot[static_cast<std::size_t>(i)];
  }
  double l_plus = 0.0, l_minus = 0.0;
  Flow(t + h, plus.data(), nullptr, &l_plus);
  Flow(t - h, minus.data(), nullptr, &l_minus);
  return (l_plus - l_minus) / (2.0 * h);
}

int MechanicalRun::Rhs(double t, const double* y, double* ydot, void* data) {
  MechanicalRun& run = *static_cast<MechanicalRun*>(data);
  try {
    const int n = run.n_;
    // The reference once, for its own rows of ẏ and for the law (which a held or sliding input
    // does not call).
    const bool law_reads_it = !run.implementation().sampled() && !run.sliding_.active();
    ReferenceAt& reference = run.rhs_reference_;
    if (run.integrated_ || law_reads_it) run.Reference(t, y, &reference.q, &reference.v, &reference.a);
    if (run.integrated_) {
      Eigen::Map<VectorXd>(ydot, n) = reference.v;
      Eigen::Map<VectorXd>(ydot + n, n) = reference.a;
    }
    const VectorXd a = run.Flow(t, y, nullptr, nullptr, law_reads_it ? &reference : nullptr);
    Eigen::Map<VectorXd>(ydot + run.plant_offset(), n) = run.Plant(y, n);
    Eigen::Map<VectorXd>(ydot + run.plant_offset() + n, n) = a;
    if (run.basis_) run.basis_->Derivative(y + run.basis_offset(), ydot + run.basis_offset());
    if (!a.allFinite()) {
      run.model_error_ = "the plant's acceleration is not finite at t = " + FormatShortest(t);
      return -1;
    }
    return 0;
  } catch (const std::exception& e) {
    run.model_error_ = e.what();
    return -1;
  }
}

int MechanicalRun::Roots(double t, const double* y, double* g, void* data) {
  MechanicalRun& run = *static_cast<MechanicalRun*>(data);
  try {
    // In the root functions' workspace: the states and the reference keep their storage.
    RootsWorkspace& ws = run.roots_workspace_;
    const VectorXd& xq = ws.x_q = Eigen::Map<const VectorXd>(y + run.plant_offset(), run.n_);
    const VectorXd& xv = ws.x_v = Eigen::Map<const VectorXd>(y + run.plant_offset() + run.n_, run.n_);
    if (run.integrated_) {
      ws.r_q = Eigen::Map<const VectorXd>(y, run.n_);
      ws.r_v = Eigen::Map<const VectorXd>(y + run.n_, run.n_);
    }
    g[0] = run.integrated_ ? run.model_.CalcGap(ws.r_q) : 1.0;
    ReferenceAt& reference = ws.reference;
    if (run.num_switching_ > 0) run.Reference(t, y, &reference.q, &reference.v, &reference.a);
    // The plant's acceleration, once: in contact its flow gives λ, and the switching rates need it.
    VectorXd xa;
    if (run.contact_) {
      xa = run.Flow(t, y, nullptr, &g[1], run.num_switching_ > 0 ? &reference : nullptr);  // λ
    } else {
      g[1] = run.model_.CalcGap(xq);
    }
    if (run.num_switching_ > 0) {
      const VectorXd &rq = reference.q, &rv = reference.v, &ra = reference.a;
      if (run.contact_) {  // the state on the constraint, which the flow above computed (LawState)
        ws.law_q = run.flow_workspace_.x.q;
        ws.law_v = run.flow_workspace_.x.v;
      }
      const VectorXd& lq = run.contact_ ? ws.law_q : xq;
      const VectorXd& lv = run.contact_ ? ws.law_v : xv;
      run.p_.law->SwitchingFunctions(run.model_, t, rq, rv, lq, lv, g + 4);
      // Sliding: its surface is not watched (s_i stays 0); α falling to 0 or 1 − α to 0 ends it.
      double* exits = g + 4 + run.num_switching_;
      exits[0] = exits[1] = 1.0;
      // Under CVODE the rates σ_i ṡ_i (σ_i the sign s_i had where the segment began), watched
      // rising through 0: a minimum of σ_i s_i, where a dip across the surface and back within
      // one step is found (as for the gaps). The exact integrator decides the signs itself.
      double* rates = g + 6 + run.num_switching_;
      std::fill(rates, rates + run.num_switching_, 1.0);
      if (!run.exact_segment_ && !run.switch_sign_.empty()) {
        if (!run.contact_) xa = run.Flow(t, y, nullptr, nullptr, &reference);
        std::vector<double>& s_dot = ws.s_dot;
        s_dot.resize(static_cast<std::size_t>(run.num_switching_));
        if (run.p_.law->SwitchingRates(run.model_, t, rq, rv, ra, lq, lv, xa, s_dot.data())) {
          for (int i = 0; i < run.num_switching_; ++i) {
            if (i != run.sliding_.function) rates[i] = run.switch_sign_[static_cast<std::size_t>(i)] * s_dot[static_cast<std::size_t>(i)];
          }
        }
      }
      if (run.sliding_.active()) {
        // α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋) reaches 1 where ṡ₊ + k s = 0 (F₊ turns away: leave into
        // s_i > 0) and 0 where ṡ₋ + k s = 0 (leave into s_i < 0). Those two are watched, not
        // α itself: they are smooth where α, a ratio, can spike within a step.
        const int i = run.sliding_.function;
        SurfaceRates across;
        VectorXd up, um;
        run.RatesAcross(t, y, run.Terms(t, lq, lv), i, run.sliding_.mode_positive,
                        run.sliding_.mode_negative, &across, &up, &um);
        const double ks = run.o_.sliding_stabilization * g[4 + i];
        exits[0] = -(across.positive + ks);
        exits[1] = across.negative + ks;
        g[4 + i] = 1.0;
      }
    }
    g[2] = g[3] = 1.0;
    if (!run.exact_segment_) {
      Eigen::RowVectorXd& W = ws.W;
      if (run.contact_) {
        g[2] = run.ContactForceRate(t, y);
      } else {
        run.model_.CalcGapJacobian(xq, &W);
        g[2] = W.dot(xv);
      }
      if (run.integrated_) {
        run.model_.CalcGapJacobian(ws.r_q, &W);
        g[3] = W.dot(ws.r_v);
      }
    }
    // A rate that is exactly zero (a copy at rest, a flat stretch) reports +DBL_MIN: a root
    // function that stays exactly zero at and just after a root return is an error for CVODE
    // (cvRcheck2) when the segment goes on past an extremum, and ±DBL_MIN is lost in any
    // nonzero value (as SegmentEventSet does in 1 DOF).
    auto nonzero = [](double& c) {
      if (c == 0.0) c = std::numeric_limits<double>::min();
    };
    nonzero(g[2]);
    nonzero(g[3]);
    for (int i = 0; i < run.num_switching_; ++i) nonzero(g[6 + run.num_switching_ + i]);
    return 0;
  } catch (const std::exception& e) {
    run.model_error_ = e.what();
    return -1;
  }
}

}  // namespace hytrack
