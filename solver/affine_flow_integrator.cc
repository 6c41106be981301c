#include "hytrack/solver/affine_flow_integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <cvode/cvode.h>

#include "hytrack/solver/polynomial_sign.h"

namespace hytrack {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Probe directions of the affinity check: irrational, so no accident of the model cancels them.
// Beyond the first four: fractional parts of multiples of the golden ratio, alternating in sign.
constexpr double kCheckDirection[4] = {0.6180339887498949, -0.4142135623730950,
                                       0.7320508075688772, -0.2360679774997897};
double CheckDirection(int i) {
  if (i < 4) return kCheckDirection[i];
  const double f = std::fmod((i + 1) * 0.6180339887498949, 1.0);
  return (i % 2 == 0 ? 1.0 : -1.0) * (0.1 + 0.8 * f);
}
// Relative size a non-affine or time-dependent term must have to fail the check; rounding of the
// probes themselves is ~1e-15.
constexpr double kAffineTolerance = 1e-9;

}  // namespace

template <int kMaxSize>
BasicAffineFlowIntegrator<kMaxSize>::BasicAffineFlowIntegrator(const SegmentSystem& system,
                                           const SimulatorOptions& options)
    : system_(system),
      options_(options),
      n_(system.size),
      num_roots_(static_cast<int>(system.root_directions.size())),
      models_(num_roots_),
      ignored_(num_roots_, 0),
      g_lo_(num_roots_),
      g_hi_(num_roots_),
      g_mid_(num_roots_),
      active_(num_roots_, 1),
      found_(num_roots_, 0) {
  if (n_ < 1 || n_ > kMaxSize) {
    throw std::invalid_argument("AffineFlowIntegrator: system size " + std::to_string(n_) +
                                " is not in [1, " + std::to_string(kMaxSize) + "]");
  }
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Linearize() {
  double f0[kMaxSize], yp[kMaxSize], fp[kMaxSize], scale[kMaxSize];
  ++rhs_evals_;
  if (system_.rhs(t_, y_, f0, system_.data) != 0) return CV_RHSFUNC_FAIL;
  for (int i = 0; i < n_; ++i) {
    scale[i] = std::max(1.0, std::abs(y_[i]));
    std::copy(y_, y_ + n_, yp);
    yp[i] += scale[i];
    ++rhs_evals_;
    if (system_.rhs(t_, yp, fp, system_.data) != 0) return CV_RHSFUNC_FAIL;
    for (int j = 0; j < n_; ++j) a_[j][i] = (fp[j] - f0[j]) / scale[i];
  }
  for (int j = 0; j < n_; ++j) {
    b_[j] = f0[j];
    for (int i = 0; i < n_; ++i) b_[j] -= a_[j][i] * y_[i];
  }

  // The checks: F at a further state, and at a later time, against A y + b.
  auto check = [&](double t, const double* y, const char* what) {
    double f[kMaxSize];
    ++rhs_evals_;
    if (system_.rhs(t, y, f, system_.data) != 0) return CV_RHSFUNC_FAIL;
    for (int j = 0; j < n_; ++j) {
      double predicted = b_[j], size = std::abs(b_[j]) + std::abs(f0[j]);
      for (int i = 0; i < n_; ++i) {
        predicted += a_[j][i] * y[i];
        size += std::abs(a_[j][i]) * scale[i];
      }
      if (std::abs(f[j] - predicted) > kAffineTolerance * std::max(size, 1.0)) {
        std::ostringstream m;
        m.precision(17);
        m << "method affine: the right-hand side is not " << what << " at t = " << t_
          << ": component " << j << " is " << f[j] << " where the affine fit gives " << predicted
          << " (use adams or bdf for this model)";
        error_ = m.str();
        return CV_ILL_INPUT;
      }
    }
    return 0;
  };
  for (int i = 0; i < n_; ++i) yp[i] = y_[i] + CheckDirection(i) * scale[i];
  int flag = check(t_, yp, "affine in the state");
  if (flag != 0) return flag;
  flag = check(t_ + 0.5 * std::min(1.0, stop_time_ - t_), y_, "constant in time");
  if (flag != 0) return flag;

  // Step bound: ‖A h‖∞ ≤ 1/2, so the terms of the series fall at least like 2^-k / k!.
  double norm = 0.0;
  for (int j = 0; j < n_; ++j) {
    double row = 0.0;
    for (int i = 0; i < n_; ++i) row += std::abs(a_[j][i]);
    norm = std::max(norm, row);
  }
  h_max_ = norm > 0.0 ? 0.5 / norm : std::numeric_limits<double>::infinity();
  if (options_.max_step > 0.0) h_max_ = std::min(h_max_, options_.max_step);
  // A stiff segment (a large ‖A‖) would need more steps than the run may take: say so now.
  const double steps_needed = (stop_time_ - t_) / h_max_;
  if (steps_needed > static_cast<double>(options_.max_steps)) {
    std::ostringstream m;
    m.precision(17);
    m << "method affine: |A|_inf = " << norm << " limits the step to " << h_max_ << " s, so the "
      << "segment [" << t_ << ", " << stop_time_ << "] would need " << steps_needed
      << " steps, more than SimulatorOptions::max_steps = " << options_.max_steps
      << " (the model is stiff: use bdf)";
    error_ = m.str();
    return CV_TOO_MUCH_WORK;
  }
  return 0;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Restart(double t, const double* y, double stop_time) {
  t_ = t;
  stop_time_ = stop_time;
  std::copy(y, y + n_, y_);
  error_.clear();
  // Until the first step the dense output is the initial state.
  t_step_ = t_;
  h_step_ = 0.0;
  num_terms_ = 1;
  std::copy(y_, y_ + n_, coefficients_[0]);
  pending_flag_ = Linearize();
  if (pending_flag_ == 0) pending_flag_ = Roots(t_, y_, g_lo_.data());
  if (pending_flag_ == 0) pending_flag_ = FitRootModels();
  if (pending_flag_ == 0) {
    std::fill(active_.begin(), active_.end(), 1);
    Activate(g_lo_.data());
  }
  fresh_ = true;
}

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

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Activate(const double* g) {
  // As in CVODE, a root function that is exactly zero where a step starts is inactive until it
  // is nonzero: a root at the start point is not reported again.
  for (int i = 0; i < num_roots_; ++i) active_[i] = g[i] != 0.0;
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Roots(double t, const double* y, double* g) {
  ++root_evals_;
  return system_.roots(t, y, g, system_.data) != 0 ? CV_RTFUNC_FAIL : 0;
}

template <int kMaxSize>
inline bool BasicAffineFlowIntegrator<kMaxSize>::Reportable(int i, double before, double after) const {
  if (!active_[i] || ignored_[i]) return false;
  const int direction = system_.root_directions[i];
  if (before > 0.0 && after <= 0.0) return direction <= 0;
  if (before < 0.0 && after >= 0.0) return direction >= 0;
  return false;
}

// Expand and Evaluate run over all kMaxSize lanes (unused ones are zero in a_, b_ and y_) so
// that the fixed-length loops vectorise; they are most of the method's cost.
template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Expand(double h) {
  double largest = 0.0;
  for (int j = 0; j < kMaxSize; ++j) {
    double c1 = b_[j];
    for (int i = 0; i < kMaxSize; ++i) c1 += a_[j][i] * y_[i];
    coefficients_[0][j] = y_[j];
    coefficients_[1][j] = c1;
    largest = std::max({largest, std::abs(y_[j]), std::abs(c1) * h});
  }
  int k = 1;
  int small_in_a_row = 0;
  double power = h;  // h^k
  while (k + 1 < kMaxTerms) {
    const double* c = coefficients_[k];
    double* next = coefficients_[k + 1];
    const double inverse = 1.0 / (k + 1);
    double size = 0.0;
    for (int j = 0; j < kMaxSize; ++j) {
      double s = 0.0;
      for (int i = 0; i < kMaxSize; ++i) s += a_[j][i] * c[i];
      next[j] = s * inverse;
      size = std::max(size, std::abs(next[j]));
    }
    ++k;
    power *= h;
    const double term = size * power;
    largest = std::max(largest, term);
    // Two negligible terms in a row: an oscillator's odd or even terms may vanish alone.
    small_in_a_row = term <= 0.25 * kEps * largest ? small_in_a_row + 1 : 0;
    if (small_in_a_row == 2) break;
  }
  num_terms_ = k + 1;
  t_step_ = t_;
  h_step_ = h;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Evaluate(double tau, double* y) const {
  for (int j = 0; j < kMaxSize; ++j) y[j] = coefficients_[num_terms_ - 1][j];
  for (int k = num_terms_ - 2; k >= 0; --k) {
    for (int j = 0; j < kMaxSize; ++j) y[j] = y[j] * tau + coefficients_[k][j];
  }
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Step(double* t, double* y) {
  if (pending_flag_ != 0) return pending_flag_;
  const bool to_stop = stop_time_ - t_ <= h_max_;
  const double h = to_stop ? stop_time_ - t_ : h_max_;
  Expand(h);
  ++steps_;
  int flag = ActivateAhead(h);
  double lo = 0.0, hi = 0.0, y_hi[kMaxSize];
  bool crossed = false;
  if (flag == 0) flag = Sample(h, &lo, &hi, y_hi, &crossed);
  if (flag == 0 && crossed) flag = Refine(&lo, &hi, y_hi);
  if (flag != 0) return flag;

  if (crossed) {
    // The root is reported at the bracket's right end, where the function has crossed (CVODE
    // returns the same end), with every function that crosses in the final bracket.
    for (int i = 0; i < num_roots_; ++i) {
      found_[i] = Reportable(i, g_lo_[i], g_hi_[i]) ? (g_lo_[i] < g_hi_[i] ? 1 : -1) : 0;
    }
    t_ += hi;
    h_step_ = hi;
    g_lo_.swap(g_hi_);
    Activate(g_lo_.data());
    fresh_ = true;
  } else {
    t_ = to_stop ? stop_time_ : t_ + h;
  }
  std::copy(y_hi, y_hi + n_, y_);
  *t = t_;
  std::copy(y_, y_ + n_, y);
  return crossed ? kStepRoot : (to_stop ? kStepStop : kStepTaken);
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::ActivateAhead(double h) {
  if (std::find(active_.begin(), active_.end(), 0) == active_.end()) return 0;
  // A function that is zero at the start takes its value just ahead along the flow (CVODE
  // probes the same way): after an impact x1 = 0, and a small bounce may end within the first
  // sample interval, so waiting for the first sample would miss the next impact.
  const double probe = std::min(h / kSamples, std::max(1600.0 * kEps * (std::abs(t_) + h), 1e-6 * h));
  double y_probe[kMaxSize];
  Evaluate(probe, y_probe);
  const int flag = Roots(t_ + probe, y_probe, g_mid_.data());
  if (flag != 0) return flag;
  for (int i = 0; i < num_roots_; ++i) {
    if (!active_[i] && g_mid_[i] != 0.0) {
      active_[i] = 1;
      g_lo_[i] = g_mid_[i];
    }
  }
  return 0;
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Sample(double h, double* lo, double* hi, double* y_hi, bool* crossed) {
  // Sample points: kSamples evenly spaced; in the first step after a restart or a root also
  // kEarlySamples points 16^-k of the first interval, because that is where a function that has
  // just crossed turns straight back (a sliding motion on a switching surface: CVODE sees it
  // through its tiny first steps) and two crossings within one interval would go unseen.
  points_.clear();
  if (!all_fitted_) {
    if (fresh_) {
      double point = h / kSamples;
      for (int k = 0; k < kEarlySamples; ++k) point /= 16.0;
      for (int k = 0; k < kEarlySamples; ++k, point *= 16.0) points_.push_back(point);
    }
    for (int s = 1; s < kSamples; ++s) points_.push_back(h * s / kSamples);
  }
  fresh_ = false;
  SignPoints(h);
  points_.push_back(h);
  std::sort(points_.begin(), points_.end());
  points_.erase(std::unique(points_.begin(), points_.end()), points_.end());
  while (!points_.empty() && points_.front() <= 0.0) points_.erase(points_.begin());
  const int num_points = static_cast<int>(points_.size());

  *crossed = false;
  for (int s = 0; s < num_points && !*crossed; ++s) {
    *lo = *hi;
    *hi = points_[s];
    Evaluate(*hi, y_hi);
    const int flag = Roots(t_ + *hi, y_hi, g_hi_.data());
    if (flag != 0) return flag;
    for (int i = 0; i < num_roots_; ++i) {
      if (Reportable(i, g_lo_[i], g_hi_[i])) *crossed = true;
    }
    if (!*crossed) {
      // Functions that were zero become active once they leave zero (CVODE's rule).
      for (int i = 0; i < num_roots_; ++i) {
        if (!active_[i] && g_hi_[i] != 0.0) active_[i] = 1;
      }
      g_lo_.swap(g_hi_);
    }
  }
  return 0;
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Refine(double* lo, double* hi, double* y_hi) {
  // Bracket [lo, hi] with g_lo_ before and g_hi_ after the earliest crossing. Illinois: a secant
  // estimate for each crossing function, the earliest taken; the end kept twice in a row has its
  // values halved so that the bracket shrinks from both sides.
  const double tolerance = 4.0 * kEps * (std::abs(t_) + h_step_);  // a few ulp of t
  double weight_lo = 1.0, weight_hi = 1.0;
  int kept_lo = 0, kept_hi = 0;
  double y_mid[kMaxSize];
  while (*hi - *lo > tolerance) {
    double estimate = *hi;
    for (int i = 0; i < num_roots_; ++i) {
      if (!Reportable(i, g_lo_[i], g_hi_[i])) continue;
      const double a = weight_lo * g_lo_[i], b = weight_hi * g_hi_[i];
      const double root = b == 0.0 ? *hi : *hi - b * (*hi - *lo) / (b - a);
      estimate = std::min(estimate, root);
    }
    const double margin = 0.25 * tolerance;
    estimate = std::clamp(estimate, *lo + margin, *hi - margin);
    if (!(estimate > *lo && estimate < *hi)) break;  // the bracket is at rounding level
    Evaluate(estimate, y_mid);
    const int flag = Roots(t_ + estimate, y_mid, g_mid_.data());
    if (flag != 0) return flag;
    bool before = false;
    for (int i = 0; i < num_roots_; ++i) {
      if (Reportable(i, g_lo_[i], g_mid_[i])) before = true;
    }
    if (before) {
      *hi = estimate;
      g_hi_.swap(g_mid_);
      std::copy(y_mid, y_mid + n_, y_hi);
      ++kept_lo;
      kept_hi = 0;
      weight_hi = 1.0;
      weight_lo = kept_lo >= 2 ? 0.5 * weight_lo : 1.0;
    } else {
      *lo = estimate;
      g_lo_.swap(g_mid_);
      ++kept_hi;
      kept_lo = 0;
      weight_lo = 1.0;
      weight_hi = kept_hi >= 2 ? 0.5 * weight_hi : 1.0;
    }
  }
  return 0;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::RootsFound(int* found) const {
  std::copy(found_.begin(), found_.end(), found);
}

template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::Dense(double t, double* y) const {
  const double fuzz = 16.0 * kEps * (std::abs(t_step_) + h_step_);
  if (t < t_step_ - fuzz || t > t_step_ + h_step_ + fuzz) return false;
  double v[kMaxSize];
  Evaluate(t - t_step_, v);
  std::copy(v, v + n_, y);
  return true;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::AddStatistics(SimulationStatistics* stats) const {
  stats->steps += steps_;
  stats->rhs_evals += rhs_evals_;
  stats->root_evals += root_evals_;
  stats->sampled_steps += sampled_steps_;
}

// The extended system (6) of one DOF: at most 4 states, every lane of the series computed (the
// compiler unrolls them); n-DOF models with the reference's time basis: up to 16.
template class BasicAffineFlowIntegrator<4>;
template class BasicAffineFlowIntegrator<16>;

}  // namespace hytrack
