#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <cvode/cvode.h>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/affine_flow_probes.h"
#include "hytrack/solver/polynomial_sign.h"

// AffineFlowIntegrator, continued: the root functions' quadratic models and the certified
// signs on a step (the file comment of affine_flow_integrator.h, "Root functions: the
// guarantee"). The series, the steps and the root location are in affine_flow_integrator.cc.

namespace hytrack {

using namespace affine_flow;

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::FitRootModels() {
  const int m = num_roots_;
  if (!options_.certify_roots) {  // the sampled step-end checks alone, to measure them
    for (RootModel& model : models_) model = RootModel();
    std::fill(ignored_.begin(), ignored_.end(), 0);
    all_fitted_ = false;
    return 0;
  }
  if (have_models_ && ReuseRootModels()) return 0;
  std::fill(ignored_.begin(), ignored_.end(), 0);  // the probes see every function
  std::copy(y_, y_ + n_, y0_);
  for (int i = 0; i < n_; ++i) probe_scale_[i] = std::max(1.0, std::abs(y_[i]));
  // g at y0 ± s_i e_i and y0 + s_i e_i + s_j e_j: central differences give ∇g and H exactly for
  // a quadratic g, up to rounding.
  std::vector<double>& plus = fit_plus_;
  std::vector<double>& minus = fit_minus_;
  std::vector<double>& both = fit_both_;
  std::vector<double>& v = fit_check_;
  plus.resize(n_ * m);
  minus.resize(n_ * m);
  both.resize(n_ * n_ * m);
  v.resize(m);
  double y[kMaxSize];
  for (int i = 0; i < n_; ++i) {
    std::copy(y0_, y0_ + n_, y);
    y[i] = y0_[i] + probe_scale_[i];
    int flag = Roots(t_, y, &plus[i * m]);
    if (flag != 0) return flag;
    y[i] = y0_[i] - probe_scale_[i];
    flag = Roots(t_, y, &minus[i * m]);
    if (flag != 0) return flag;
    for (int j = i + 1; j < n_; ++j) {
      std::copy(y0_, y0_ + n_, y);
      y[i] += probe_scale_[i];
      y[j] += probe_scale_[j];
      flag = Roots(t_, y, &both[(i * n_ + j) * m]);
      if (flag != 0) return flag;
    }
  }
  // The verification: a further state, at a later time (the functions must not depend on t).
  double d[kMaxSize];
  for (int i = 0; i < n_; ++i) {
    d[i] = CheckDirection(i) * probe_scale_[i];
    y[i] = y0_[i] + d[i];
  }
  const int flag = Roots(t_ + 0.5 * std::min(1.0, stop_time_ - t_), y, v.data());
  if (flag != 0) return flag;
  all_fitted_ = true;
  for (int k = 0; k < m; ++k) {
    RootModel& model = models_[k];
    model = RootModel();
    // A companion comes after its function: when that one fitted, the companion is not needed.
    const int of = system_.companion_of.empty() ? -1 : system_.companion_of[k];
    if (of >= 0 && models_[of].fitted) {
      ignored_[k] = 1;
      continue;
    }
    model.g0 = g_lo_[k];
    model.scale = std::abs(model.g0);
    for (int i = 0; i < n_; ++i) {
      const double gp = plus[i * m + k], gm = minus[i * m + k], si = probe_scale_[i];
      model.scale = std::max({model.scale, std::abs(gp), std::abs(gm)});
      model.grad[i] = (gp - gm) / (2.0 * si);
      model.hessian[i][i] = (gp - 2.0 * model.g0 + gm) / (si * si);
    }
    for (int i = 0; i < n_; ++i) {
      for (int j = i + 1; j < n_; ++j) {
        const double gij = both[(i * n_ + j) * m + k];
        model.scale = std::max(model.scale, std::abs(gij));
        const double h = (gij - plus[i * m + k] - plus[j * m + k] + model.g0) /
                         (probe_scale_[i] * probe_scale_[j]);
        model.hessian[i][j] = model.hessian[j][i] = h;
      }
    }
    double predicted = model.g0, hd[kMaxSize] = {};
    for (int i = 0; i < n_; ++i) {
      predicted += model.grad[i] * d[i];
      for (int j = 0; j < n_; ++j) hd[i] += model.hessian[i][j] * d[j];
      predicted += 0.5 * d[i] * hd[i];
      for (int j = 0; j < n_; ++j) model.linear = model.linear && model.hessian[i][j] == 0.0;
    }
    model.fit_error = std::abs(v[k] - predicted);
    model.fitted = std::isfinite(predicted) &&
                   model.fit_error <= kAffineTolerance * std::max(model.scale, 1e-300);
    model.constant = model.linear;
    for (int i = 0; i < n_; ++i) model.constant = model.constant && model.grad[i] == 0.0;
  }
  for (int k = 0; k < m; ++k) all_fitted_ = all_fitted_ && (models_[k].fitted || ignored_[k]);
  have_models_ = true;
  return 0;
}

// Most restarts change no root function (r1, x1 and a law's s_i are the same functions all run
// long; only masks and pieces change). The previous models, moved to the new centre y, are kept
// when they reproduce g at y and at the same kind of verification probe a fit gets; otherwise
// FitRootModels fits anew. Ignored companions are not checked (they are not used).
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::ReuseRootModels() {
  if (!all_fitted_) return false;
  const int m = num_roots_;
  double d_center[kMaxSize], d_probe[kMaxSize], y[kMaxSize], scale[kMaxSize];
  for (int i = 0; i < n_; ++i) {
    scale[i] = std::max(1.0, std::abs(y_[i]));
    y[i] = y_[i] + CheckDirection(i) * scale[i];
    d_center[i] = y_[i] - y0_[i];
    d_probe[i] = y[i] - y0_[i];
  }
  std::vector<double>& v = fit_check_;
  v.resize(m);
  if (Roots(t_ + 0.5 * std::min(1.0, stop_time_ - t_), y, v.data()) != 0) return false;
  auto predict = [&](const RootModel& model, const double* d) {
    double value = model.g0;
    for (int a = 0; a < n_; ++a) {
      value += model.grad[a] * d[a];
      for (int b = 0; b < n_; ++b) value += 0.5 * d[a] * model.hessian[a][b] * d[b];
    }
    return value;
  };
  std::vector<double>& errors = fit_plus_;  // reused as scratch: the models' errors here
  errors.resize(m);
  for (int k = 0; k < m; ++k) {
    if (ignored_[k]) continue;
    const RootModel& model = models_[k];
    const double at_center = predict(model, d_center), at_probe = predict(model, d_probe);
    const double size = std::max({model.scale, std::abs(g_lo_[k]), std::abs(v[k]), 1e-300});
    errors[k] = std::max(std::abs(at_center - g_lo_[k]), std::abs(at_probe - v[k]));
    if (!(errors[k] <= kAffineTolerance * size)) return false;
  }
  // Move every model to the new centre: g0 ← g(y), ∇g ← ∇g + H d; H is unchanged.
  for (int k = 0; k < m; ++k) {
    if (ignored_[k]) continue;
    RootModel& model = models_[k];
    double grad[kMaxSize];
    for (int a = 0; a < n_; ++a) {
      grad[a] = model.grad[a];
      for (int b = 0; b < n_; ++b) grad[a] += model.hessian[a][b] * d_center[b];
    }
    model.g0 = g_lo_[k];
    std::copy(grad, grad + n_, model.grad);
    model.scale = std::max({model.scale, std::abs(g_lo_[k]), std::abs(v[k])});
    model.fit_error = std::max(model.fit_error, errors[k]);
  }
  std::copy(y_, y_ + n_, y0_);
  std::copy(scale, scale + n_, probe_scale_);
  return true;
}

// g(y(τ)) on the current step as a polynomial in τ, from the model and the series: with
// d(τ) = y(τ) − y0 = Σ e_k τ^k (e_0 = y(t_step) − y0, e_k = c_k), its coefficients are
// g0 [m = 0] + ∇gᵀe_m + ½ Σ_{k+l=m} e_kᵀ H e_l. `margin` bounds the model's own error there.
template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Displacement(double h) {
  reach_ = 0.0;
  step_ = h;
  for (int k = 0; k < num_terms_; ++k) {
    for (int j = 0; j < n_; ++j) e_[k][j] = coefficients_[k][j] - (k == 0 ? y0_[j] : 0.0);
  }
  for (int j = 0; j < n_; ++j) {
    double moved = 0.0, power = 1.0;
    for (int k = 1; k < num_terms_; ++k) {
      power *= h;
      moved += std::abs(e_[k][j]) * power;
    }
    delta_[j] = moved;
    reach_ = std::max(reach_, (std::abs(e_[0][j]) + moved) / probe_scale_[j]);
  }
}

// The cheap test first: with g_s = g(y(0)) and ∇g_s = ∇g + H e_0 at the step's start, the exact
// quadratic gives |g(y(τ)) − g_s| ≤ Σ_j |∇g_s,j| Δ_j + ½ Σ_ij |H_ij| Δ_i Δ_j, Δ_j = Σ_{k≥1}
// |c_k,j| h^k. When |g_s| exceeds that and the margin, g keeps its sign on the whole step.
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::Excluded(int i) const {
  const RootModel& model = models_[i];
  double g_s = model.g0, variation = 0.0;
  for (int a = 0; a < n_; ++a) {
    double grad_s = model.grad[a];
    for (int b = 0; b < n_; ++b) grad_s += model.hessian[a][b] * e_[0][b];
    g_s += (model.grad[a] + 0.5 * (grad_s - model.grad[a])) * e_[0][a];
    variation += std::abs(grad_s) * delta_[a];
    for (int b = 0; b < n_; ++b) variation += 0.5 * std::abs(model.hessian[a][b]) * delta_[a] * delta_[b];
  }
  const double growth = (1.0 + reach_) * (1.0 + reach_);
  const double margin = growth * (64.0 * kEps * model.scale + 4.0 * model.fit_error);
  return std::abs(g_s) > variation + margin + 64.0 * kEps * (std::abs(g_s) + variation);
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::PolynomialOf(int i, double* p, int* degree, double* margin) const {
  const RootModel& model = models_[i];
  const int terms = num_terms_;
  const auto& e = e_;
  const double reach = reach_;
  *degree = model.linear ? terms - 1 : 2 * (terms - 1);
  for (int k = 0; k <= *degree; ++k) p[k] = 0.0;
  p[0] = model.g0;
  for (int k = 0; k < terms; ++k) {
    for (int j = 0; j < n_; ++j) p[k] += model.grad[j] * e[k][j];
  }
  if (!model.linear) {
    double he[kMaxTerms][kMaxSize];
    for (int l = 0; l < terms; ++l) {
      for (int a = 0; a < n_; ++a) {
        double sum = 0.0;
        for (int b = 0; b < n_; ++b) sum += model.hessian[a][b] * e[l][b];
        he[l][a] = sum;
      }
    }
    for (int k = 0; k < terms; ++k) {
      for (int l = 0; l < terms; ++l) {
        double dot = 0.0;
        for (int a = 0; a < n_; ++a) dot += e[k][a] * he[l][a];
        p[k + l] += 0.5 * dot;
      }
    }
  }
  // The fitted coefficients carry rounding of relative size ~ε·scale per order of |d|/s; the
  // verified fit error grows at most like (1 + reach)² away from y0.
  const double growth = (1.0 + reach) * (1.0 + reach);
  *margin = growth * (64.0 * kEps * model.scale + 4.0 * model.fit_error);
  // The scaled coefficients |p_m| h^m fall super-exponentially: drop the tail below a few ulp
  // of the whole and add it to the margin (a bound on it for |τ| ≤ h), so that the shifts in
  // CertifiedSign work on about half the degree.
  double total = 0.0, power = 1.0;
  std::vector<double>& scaled = scaled_;
  scaled.resize(*degree + 1);
  for (int k = 0; k <= *degree; ++k, power *= step_) total += scaled[k] = std::abs(p[k]) * power;
  double tail = 0.0;
  while (*degree > 1 && tail + scaled[*degree] <= 4.0 * kEps * total) tail += scaled[(*degree)--];
  *margin += tail;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::SignPoints(double h) {
  constexpr int kMaxDepth = 40;
  // Pieces per function and step before the step falls back to the regular samples: a function
  // that stays near zero over a long stretch would otherwise be split exponentially.
  constexpr int kMaxPieces = 256;
  bool sample = false;
  double p[kMaxPolynomialDegree + 1], dp[kMaxPolynomialDegree + 1];
  struct Piece {
    double a, b;
    int depth;
  };
  std::vector<Piece> stack;
  bool displaced = false;
  for (int i = 0; i < num_roots_; ++i) {
    if (!models_[i].fitted || ignored_[i] || models_[i].constant) continue;
    if (!displaced) {
      Displacement(h);
      displaced = true;
    }
    if (Excluded(i)) continue;
    int degree = 0;
    double margin = 0.0;
    PolynomialOf(i, p, &degree, &margin);
    if (CertifiedSignFromZero(p, degree, h, margin) != 0) continue;  // one sign on the step
    double size = 0.0, power = 1.0;
    for (int k = 0; k <= degree; ++k, power *= h) size += std::abs(p[k]) * power;
    if (size <= margin) continue;  // zero on the step to rounding: it does not cross
    Derivative(p, degree, dp);
    const int d_degree = std::max(degree - 1, 0);
    const double d_margin = 2.0 * margin / h;  // a crude bound on the model error's rate
    stack.assign(1, Piece{0.0, h, 0});
    int pieces = 0;
    while (!stack.empty()) {
      if (++pieces > kMaxPieces) {
        sample = true;
        break;
      }
      const Piece piece = stack.back();
      stack.pop_back();
      if (CertifiedSign(p, degree, piece.a, piece.b, margin) != 0) continue;
      if (CertifiedSign(dp, d_degree, piece.a, piece.b, d_margin) != 0 || piece.depth >= kMaxDepth) {
        points_.push_back(piece.a);  // monotone: at most one root, seen by a sign change
        points_.push_back(piece.b);
        continue;
      }
      const double mid = 0.5 * (piece.a + piece.b);
      stack.push_back(Piece{mid, piece.b, piece.depth + 1});
      stack.push_back(Piece{piece.a, mid, piece.depth + 1});
    }
  }
  if (sample) {
    ++sampled_steps_;
    for (int s = 1; s < kSamples; ++s) points_.push_back(h * s / kSamples);
  }
}

// The members above for both lane counts (the rest: affine_flow_integrator.cc).
template int BasicAffineFlowIntegrator<4>::FitRootModels();
template bool BasicAffineFlowIntegrator<4>::ReuseRootModels();
template void BasicAffineFlowIntegrator<4>::Displacement(double);
template bool BasicAffineFlowIntegrator<4>::Excluded(int) const;
template void BasicAffineFlowIntegrator<4>::PolynomialOf(int, double*, int*, double*) const;
template void BasicAffineFlowIntegrator<4>::SignPoints(double);
template int BasicAffineFlowIntegrator<16>::FitRootModels();
template bool BasicAffineFlowIntegrator<16>::ReuseRootModels();
template void BasicAffineFlowIntegrator<16>::Displacement(double);
template bool BasicAffineFlowIntegrator<16>::Excluded(int) const;
template void BasicAffineFlowIntegrator<16>::PolynomialOf(int, double*, int*, double*) const;
template void BasicAffineFlowIntegrator<16>::SignPoints(double);

}  // namespace hytrack
