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
  if (have_models_) {  // keep each function's model for when its slot comes back (ReuseRootModels)
    for (int k = 0; k < m; ++k) Stash(k);
  }
  std::fill(ignored_.begin(), ignored_.end(), 0);  // the probes see every function
  std::copy(y_, y_ + n_, y0_);
  for (int i = 0; i < n_; ++i) probe_scale_[i] = std::max(1.0, std::abs(y_[i]));
  double d[kMaxSize];
  const int flag = ProbeModels(false, m, y0_, probe_scale_, d);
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
    FitModel(k, m, g_lo_[k], probe_scale_, d, &model);
  }
  for (int k = 0; k < m; ++k) all_fitted_ = all_fitted_ && (models_[k].fitted || ignored_[k]);
  have_models_ = true;
  return 0;
}

// g at center ± s_i e_i and center + s_i e_i + s_j e_j (central differences give ∇g and H
// exactly for a quadratic g, up to rounding), and at the verification state center + d at a
// later time (the functions must not depend on t).
template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::ProbeModels(bool surface, int m, const double* center,
                                                     const double* scale, double* d) {
  std::vector<double>& plus = fit_plus_;
  std::vector<double>& minus = fit_minus_;
  std::vector<double>& both = fit_both_;
  std::vector<double>& v = fit_check_;
  plus.resize(n_ * m);
  minus.resize(n_ * m);
  both.resize(n_ * n_ * m);
  v.resize(m);
  auto g = [&](double t, const double* y, double* out) {
    if (!surface) return Roots(t, y, out);
    return system_.surface(t, y, out, system_.data) != 0 ? CV_RTFUNC_FAIL : 0;
  };
  double y[kMaxSize];
  for (int i = 0; i < n_; ++i) {
    std::copy(center, center + n_, y);
    y[i] = center[i] + scale[i];
    int flag = g(t_, y, &plus[i * m]);
    if (flag != 0) return flag;
    y[i] = center[i] - scale[i];
    flag = g(t_, y, &minus[i * m]);
    if (flag != 0) return flag;
    for (int j = i + 1; j < n_; ++j) {
      std::copy(center, center + n_, y);
      y[i] += scale[i];
      y[j] += scale[j];
      flag = g(t_, y, &both[(i * n_ + j) * m]);
      if (flag != 0) return flag;
    }
  }
  for (int i = 0; i < n_; ++i) {
    d[i] = CheckDirection(i) * scale[i];
    y[i] = center[i] + d[i];
  }
  return g(t_ + 0.5 * std::min(1.0, stop_time_ - t_), y, v.data());
}

// Function k's model from ProbeModels' values (g0 its value at the centre), verified at the
// further state.
template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::FitModel(int k, int m, double g0, const double* scale,
                                                   const double* d, RootModel* out) const {
  const std::vector<double>& plus = fit_plus_;
  const std::vector<double>& minus = fit_minus_;
  const std::vector<double>& both = fit_both_;
  const std::vector<double>& v = fit_check_;
  RootModel& model = *out;
  model.g0 = g0;
  model.scale = std::abs(model.g0);
  for (int i = 0; i < n_; ++i) {
    const double gp = plus[i * m + k], gm = minus[i * m + k], si = scale[i];
    model.scale = std::max({model.scale, std::abs(gp), std::abs(gm)});
    model.grad[i] = (gp - gm) / (2.0 * si);
    model.hessian[i][i] = (gp - 2.0 * model.g0 + gm) / (si * si);
  }
  for (int i = 0; i < n_; ++i) {
    for (int j = i + 1; j < n_; ++j) {
      const double gij = both[(i * n_ + j) * m + k];
      model.scale = std::max(model.scale, std::abs(gij));
      const double h = (gij - plus[i * m + k] - plus[j * m + k] + model.g0) / (scale[i] * scale[j]);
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
  for (int a = 0; a < n_; ++a) {
    double row = 0.0;
    for (int b = 0; b < n_; ++b) row += std::abs(model.hessian[a][b]);
    model.hessian_norm = std::max(model.hessian_norm, row);
  }
  model.fitted = std::isfinite(predicted) &&
                 model.fit_error <= kAffineTolerance * std::max(model.scale, 1e-300);
  model.constant = model.linear;
  for (int i = 0; i < n_; ++i) model.constant = model.constant && model.grad[i] == 0.0;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Stash(int k) {
  const RootModel& model = models_[k];
  if (!model.fitted || model.constant || ignored_[k]) return;
  stashed_[k] = model;
  std::copy(y0_, y0_ + kMaxSize, stash_center_[k].begin());
  have_stash_[k] = 1;
}

// Most restarts change no root function (r1, x1 and a law's s_i are the same functions all run
// long). The previous models, moved to the new centre y, are kept when they reproduce g at y and
// at the same kind of verification probe a fit gets; otherwise FitRootModels fits anew. What
// does change at restarts is which slots are in use: the event set holds an unused slot at a
// constant, and uses it again later with the same function. So a slot whose model fails is
// given (a) a constant model when g is the same at y, at the probe and at a third state (the
// probe mirrored, at t), keeping its function's model aside (Stash), or (b) that model, when it
// reproduces g at y and the probe. Ignored companions are not checked (they are not used).
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::ReuseRootModels() {
  if (!all_fitted_) return false;
  const int m = num_roots_;
  double y[kMaxSize], scale[kMaxSize];
  for (int i = 0; i < n_; ++i) {
    scale[i] = std::max(1.0, std::abs(y_[i]));
    y[i] = y_[i] + CheckDirection(i) * scale[i];
  }
  std::vector<double>& v = fit_check_;
  v.resize(m);
  if (Roots(t_ + 0.5 * std::min(1.0, stop_time_ - t_), y, v.data()) != 0) return false;
  // g − model at y and at the probe, for a model centred at `center`.
  auto error_of = [&](const RootModel& model, const double* center, int k) {
    double dc[kMaxSize], dp[kMaxSize];
    for (int a = 0; a < n_; ++a) {
      dc[a] = y_[a] - center[a];
      dp[a] = y[a] - center[a];
    }
    return std::max(std::abs(model.At(dc, n_) - g_lo_[k]), std::abs(model.At(dp, n_) - v[k]));
  };
  auto holds = [&](const RootModel& model, int k, double error) {
    const double size = std::max({model.scale, std::abs(g_lo_[k]), std::abs(v[k]), 1e-300});
    return error <= kAffineTolerance * size;
  };
  std::vector<double>& errors = fit_plus_;  // reused as scratch: the models' errors here
  errors.resize(m);
  std::vector<char>& change = reuse_change_;  // 0 keep, 1 constant, 2 the stashed model
  change.assign(m, 0);
  bool any_constant = false;
  for (int k = 0; k < m; ++k) {
    if (ignored_[k]) continue;
    errors[k] = error_of(models_[k], y0_, k);
    if (holds(models_[k], k, errors[k])) continue;
    if (g_lo_[k] == v[k]) {
      change[k] = 1;
      any_constant = true;
      continue;
    }
    if (have_stash_[k]) {
      errors[k] = error_of(stashed_[k], stash_center_[k].data(), k);
      if (holds(stashed_[k], k, errors[k])) {
        change[k] = 2;
        continue;
      }
    }
    return false;
  }
  if (any_constant) {  // a third state for the slots that look constant
    double y3[kMaxSize];
    for (int i = 0; i < n_; ++i) y3[i] = y_[i] - CheckDirection(i) * scale[i];
    std::vector<double>& g3 = fit_minus_;
    g3.resize(m);
    if (Roots(t_, y3, g3.data()) != 0) return false;
    for (int k = 0; k < m; ++k) {
      if (change[k] == 1 && g3[k] != g_lo_[k]) return false;
    }
  }
  // Move every model to the new centre: g0 ← g(y), ∇g ← ∇g + H d; H is unchanged.
  for (int k = 0; k < m; ++k) {
    if (ignored_[k]) continue;
    if (change[k] == 1) {
      Stash(k);
      RootModel constant;
      constant.fitted = constant.linear = constant.constant = true;
      constant.g0 = g_lo_[k];
      constant.scale = std::abs(g_lo_[k]);
      models_[k] = constant;
      continue;
    }
    if (change[k] == 2) models_[k] = stashed_[k];
    const double* center = change[k] == 2 ? stash_center_[k].data() : y0_;
    RootModel& model = models_[k];
    double d[kMaxSize];
    for (int a = 0; a < n_; ++a) d[a] = y_[a] - center[a];
    model.MoveGradient(d, n_);
    model.g0 = g_lo_[k];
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
  const int lanes = Lanes();
  for (int j = 0; j < lanes; ++j) e_[0][j] = coefficients_[0][j] - y0_[j];
  for (int k = 1; k < num_terms_; ++k) {
    for (int j = 0; j < lanes; ++j) e_[k][j] = coefficients_[k][j];
  }
  // Δ_j = Σ_{k≥1} |c_k,j| h^k, summed over k for all lanes at once (the same order per lane).
  double moved[kMaxSize] = {};
  double power = 1.0;
  for (int k = 1; k < num_terms_; ++k) {
    power *= h;
    for (int j = 0; j < lanes; ++j) moved[j] += std::abs(e_[k][j]) * power;
  }
  for (int j = 0; j < n_; ++j) {
    delta_[j] = moved[j];
    reach_ = std::max(reach_, (std::abs(e_[0][j]) + moved[j]) / probe_scale_[j]);
  }
}

// The cheap test first: with g_s = g(y(0)) and ∇g_s = ∇g + H e_0 at the step's start, the exact
// quadratic gives |g(y(τ)) − g_s| ≤ Σ_j |∇g_s,j| Δ_j + ½ Σ_ij |H_ij| Δ_i Δ_j, Δ_j = Σ_{k≥1}
// |c_k,j| h^k. When |g_s| exceeds that and the margin, g keeps its sign on the whole step.
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::Excluded(int i) const {
  const RootModel& model = models_[i];
  double g_s = model.g0, variation = 0.0;
  if (model.linear) {  // H = 0: the terms below without it
    for (int a = 0; a < n_; ++a) {
      g_s += model.grad[a] * e_[0][a];
      variation += std::abs(model.grad[a]) * delta_[a];
    }
  } else {
    for (int a = 0; a < n_; ++a) {
      double grad_s = model.grad[a];
      for (int b = 0; b < n_; ++b) grad_s += model.hessian[a][b] * e_[0][b];
      g_s += (model.grad[a] + 0.5 * (grad_s - model.grad[a])) * e_[0][a];
      variation += std::abs(grad_s) * delta_[a];
      for (int b = 0; b < n_; ++b) variation += 0.5 * std::abs(model.hessian[a][b]) * delta_[a] * delta_[b];
    }
  }
  const double growth = (1.0 + reach_) * (1.0 + reach_);
  const double margin = growth * (64.0 * kEps * model.scale + 4.0 * model.fit_error);
  return std::abs(g_s) > variation + margin + 64.0 * kEps * (std::abs(g_s) + variation);
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::PolynomialOf(int i, double* p, int* degree, double* margin) const {
  const RootModel& model = models_[i];
  const int terms = num_terms_;
  const int lanes = Lanes();
  const auto& e = e_;
  const double reach = reach_;
  *degree = model.linear ? terms - 1 : 2 * (terms - 1);
  for (int k = 0; k <= *degree; ++k) p[k] = 0.0;
  p[0] = model.g0;
  for (int k = 0; k < terms; ++k) {
    double sum = 0.0;
    for (int j = 0; j < lanes; ++j) sum += model.grad[j] * e[k][j];
    p[k] += sum;
  }
  // The fitted coefficients carry rounding of relative size ~ε·scale per order of |d|/s; the
  // verified fit error grows at most like (1 + reach)² away from y0.
  const double growth = (1.0 + reach) * (1.0 + reach);
  *margin = growth * (64.0 * kEps * model.scale + 4.0 * model.fit_error);
  if (!model.linear) {
    // ½ Σ_{k,l} e_kᵀH e_l τ^{k+l}. The series falls like (‖A‖h)^k/k!, so the pairs with large
    // k + l are below rounding: with ν_k = Σ_a |e_k,a| h^k and μ_l = ‖H‖∞ max_a |e_l,a| h^l,
    // |e_kᵀH e_l| h^{k+l} ≤ ν_k μ_l. The pairs with k + l > D are dropped when the sum of those
    // bounds is at most a few ulp of the polynomial's size, and that bound joins the margin.
    // The kept pairs are summed once each (e_kᵀH e_l = e_lᵀH e_k: H is symmetric).
    double nu[kMaxTerms], mu[kMaxTerms], suffix[kMaxTerms + 1];
    double power = 1.0, size = 0.0;
    for (int l = 0; l < terms; ++l, power *= step_) {
      double largest = 0.0, l1 = 0.0;
      for (int a = 0; a < lanes; ++a) {
        largest = std::max(largest, std::abs(e[l][a]));
        l1 += std::abs(e[l][a]);
      }
      nu[l] = l1 * power;
      mu[l] = model.hessian_norm * largest * power;
      size += std::abs(p[l]) * power;  // the linear part's size (see below)
    }
    suffix[terms] = 0.0;
    for (int l = terms - 1; l >= 0; --l) suffix[l] = suffix[l + 1] + mu[l];
    // The bound of the dropped pairs (k, l), k + l > d, over ordered pairs with the factor ½.
    auto dropped = [&](int d) {
      double bound = 0.0;
      for (int k = 0; k < terms; ++k) {
        const int first = std::max(0, d - k + 1);
        if (first < terms) bound += nu[k] * suffix[first];
      }
      return 0.5 * bound * (1.0 + 1e-10);
    };
    // `size`, the linear part's Σ|p_m| h^m, estimates the whole; it errs low when the quadratic
    // part dominates, which only keeps more pairs. The smallest d whose dropped pairs are below
    // the threshold, by bisection (dropped() decreases in d).
    const double threshold = 4.0 * kEps * std::max(size, *margin);
    int lo = 1, hi = 2 * (terms - 1);  // dropped(hi) = 0
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (dropped(mid) <= threshold) {
        hi = mid;
      } else {
        lo = mid + 1;
      }
    }
    const int d = hi;
    const double tail = dropped(d);
    double he[kMaxTerms][kMaxSize];
    const int used = std::min(terms, d + 1);
    for (int l = 0; l < used; ++l) {
      for (int a = 0; a < lanes; ++a) {
        double sum = 0.0;
        for (int b = 0; b < lanes; ++b) sum += model.hessian[a][b] * e[l][b];
        he[l][a] = sum;
      }
    }
    for (int k = 0; k < used && 2 * k <= d; ++k) {
      double dot = 0.0;
      for (int a = 0; a < lanes; ++a) dot += e[k][a] * he[k][a];
      p[2 * k] += 0.5 * dot;
      for (int l = k + 1; l < used && k + l <= d; ++l) {
        double cross = 0.0;
        for (int a = 0; a < lanes; ++a) cross += e[k][a] * he[l][a];
        p[k + l] += cross;
      }
    }
    *degree = std::max(d, terms - 1);  // above d only the linear part's terms
    *margin += tail;
  }
  // The scaled coefficients |p_m| h^m fall super-exponentially: drop the tail below a few ulp
  // of the whole and add it to the margin (a bound on it for |τ| ≤ h), so that the shifts in
  // CertifiedSign work on about half the degree.
  double total = 0.0, power = 1.0;
  double scaled[kMaxPolynomialDegree + 1];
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
  std::vector<Piece>& stack = pieces_;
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
    // The whole step first, by the cheap bound on p′ at τ = 0: monotone on [0, h] gives the
    // points a one-sign step would (0 and h are sample points anyway), so the Taylor shifts
    // below are needed only when this fails.
    if (CertifiedSignFromZero(dp, d_degree, h, d_margin) != 0) {
      points_.push_back(0.0);
      points_.push_back(h);
      continue;
    }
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
template int BasicAffineFlowIntegrator<4>::ProbeModels(bool, int, const double*, const double*, double*);
template void BasicAffineFlowIntegrator<4>::FitModel(int, int, double, const double*, const double*, RootModel*) const;
template bool BasicAffineFlowIntegrator<4>::ReuseRootModels();
template void BasicAffineFlowIntegrator<4>::Stash(int);
template void BasicAffineFlowIntegrator<4>::Displacement(double);
template bool BasicAffineFlowIntegrator<4>::Excluded(int) const;
template void BasicAffineFlowIntegrator<4>::PolynomialOf(int, double*, int*, double*) const;
template void BasicAffineFlowIntegrator<4>::SignPoints(double);
template int BasicAffineFlowIntegrator<16>::FitRootModels();
template int BasicAffineFlowIntegrator<16>::ProbeModels(bool, int, const double*, const double*, double*);
template void BasicAffineFlowIntegrator<16>::FitModel(int, int, double, const double*, const double*, RootModel*) const;
template bool BasicAffineFlowIntegrator<16>::ReuseRootModels();
template void BasicAffineFlowIntegrator<16>::Stash(int);
template void BasicAffineFlowIntegrator<16>::Displacement(double);
template bool BasicAffineFlowIntegrator<16>::Excluded(int) const;
template void BasicAffineFlowIntegrator<16>::PolynomialOf(int, double*, int*, double*) const;
template void BasicAffineFlowIntegrator<16>::SignPoints(double);

}  // namespace hytrack
