#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <cvode/cvode.h>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/affine_flow_probes.h"

// AffineFlowIntegrator, continued: a sliding segment (SegmentSystem::side_rhs). On a switching
// surface s = 0 that both modes' fields push into, Filippov's solution follows
//   F = F₋ + α (F₊ − F₋),   α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋),   ṡ± = ∇s · F±   (sliding_motion.h).
// F is not affine (α is a ratio of quadratics), but it is built from pieces that are: F± are
// affine on the segment (the modes' closed loops) and law (12)'s and [11]'s s are quadratic in
// the state. From their models the Taylor coefficients of y(τ) follow order by order (the
// recursion for a product and for a ratio of series), so the step's series is the solution to
// rounding as on the affine segments, and the root functions' certified signs, the root
// location and the dense output work on it unchanged. The models are fitted at the restart and
// checked there: F± at a further state and a later time as Linearize checks F, the quadratic s
// at a further state, and the assembled F against the run's own sliding right-hand side at y0
// and at a further state. A failure is reported by the next Step, and SimulationRun integrates
// that segment with CVODE instead.

namespace hytrack {

using namespace affine_flow;

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::FitSlidingField() {
  SlidingModel& m = sliding_model_;
  m.stabilization = system_.sliding_stabilization;
  double scale[kMaxSize] = {}, yp[kMaxSize] = {}, f0[kMaxSize] = {}, fp[kMaxSize] = {};
  for (int i = 0; i < n_; ++i) scale[i] = std::max(1.0, std::abs(y_[i]));
  auto fail = [this](const std::string& what) {
    std::ostringstream text;
    text.precision(17);
    text << "method affine: the sliding field at t = " << t_ << " is not built from affine "
         << "fields and a quadratic surface (" << what << ")";
    error_ = text.str();
    return CV_ILL_INPUT;
  };
  // F₊ into a_plus, b_plus and F₋ into a_, b_ (n + 1 evaluations each), each checked at a
  // further state and at a later time.
  for (const int side : {+1, -1}) {
    double(*a)[kMaxSize] = side > 0 ? m.a_plus : a_;
    double* b = side > 0 ? m.b_plus : b_;
    rhs_evals_ += n_ + 3;
    if (system_.side_rhs(t_, y_, side, f0, system_.data) != 0) return CV_RHSFUNC_FAIL;
    for (int i = 0; i < n_; ++i) {
      std::copy(y_, y_ + n_, yp);
      yp[i] += scale[i];
      if (system_.side_rhs(t_, yp, side, fp, system_.data) != 0) return CV_RHSFUNC_FAIL;
      for (int j = 0; j < n_; ++j) a[j][i] = (fp[j] - f0[j]) / scale[i];
    }
    for (int j = 0; j < n_; ++j) {
      b[j] = f0[j];
      for (int i = 0; i < n_; ++i) b[j] -= a[j][i] * y_[i];
    }
    for (int check = 0; check < 2; ++check) {
      const double t = check == 0 ? t_ : t_ + 0.5 * std::min(1.0, stop_time_ - t_);
      for (int i = 0; i < n_; ++i) yp[i] = y_[i] + (check == 0 ? CheckDirection(i) * scale[i] : 0.0);
      if (system_.side_rhs(t, yp, side, fp, system_.data) != 0) return CV_RHSFUNC_FAIL;
      for (int j = 0; j < n_; ++j) {
        double predicted = b[j], size = std::abs(b[j]) + std::abs(f0[j]);
        for (int i = 0; i < n_; ++i) {
          predicted += a[j][i] * yp[i];
          size += std::abs(a[j][i]) * scale[i];
        }
        if (std::abs(fp[j] - predicted) > kAffineTolerance * std::max(size, 1.0)) {
          return fail(std::string(side > 0 ? "F+" : "F-") + (check == 0 ? " is not affine" : " depends on t"));
        }
      }
    }
  }
  // s by central differences, exact for a quadratic up to rounding, checked at a further state.
  double sp[kMaxSize] = {}, sm[kMaxSize] = {};
  if (system_.surface(t_, y_, &m.s0, system_.data) != 0) return CV_RTFUNC_FAIL;
  std::copy(y_, y_ + n_, m.center);
  for (int i = 0; i < n_; ++i) {
    std::copy(y_, y_ + n_, yp);
    yp[i] = y_[i] + scale[i];
    if (system_.surface(t_, yp, &sp[i], system_.data) != 0) return CV_RTFUNC_FAIL;
    yp[i] = y_[i] - scale[i];
    if (system_.surface(t_, yp, &sm[i], system_.data) != 0) return CV_RTFUNC_FAIL;
    m.grad[i] = (sp[i] - sm[i]) / (2.0 * scale[i]);
    m.hessian[i][i] = (sp[i] - 2.0 * m.s0 + sm[i]) / (scale[i] * scale[i]);
  }
  double size = std::abs(m.s0);
  for (int i = 0; i < n_; ++i) {
    size = std::max({size, std::abs(sp[i]), std::abs(sm[i])});
    for (int j = i + 1; j < n_; ++j) {
      std::copy(y_, y_ + n_, yp);
      yp[i] += scale[i];
      yp[j] += scale[j];
      double both = 0.0;
      if (system_.surface(t_, yp, &both, system_.data) != 0) return CV_RTFUNC_FAIL;
      size = std::max(size, std::abs(both));
      m.hessian[i][j] = m.hessian[j][i] = (both - sp[i] - sp[j] + m.s0) / (scale[i] * scale[j]);
    }
  }
  double d[kMaxSize] = {}, s_check = 0.0;
  for (int i = 0; i < n_; ++i) {
    d[i] = CheckDirection(i) * scale[i];
    yp[i] = y_[i] + d[i];
  }
  if (system_.surface(t_, yp, &s_check, system_.data) != 0) return CV_RTFUNC_FAIL;
  double predicted = m.s0;
  for (int i = 0; i < n_; ++i) {
    predicted += m.grad[i] * d[i];
    for (int j = 0; j < n_; ++j) predicted += 0.5 * d[i] * m.hessian[i][j] * d[j];
  }
  if (std::abs(s_check - predicted) > kAffineTolerance * std::max(size, 1.0)) {
    return fail("s is not quadratic");
  }
  // The assembled field against the run's own sliding right-hand side, at y0 and nearby.
  for (const double step : {0.0, 1e-3}) {
    for (int i = 0; i < n_; ++i) yp[i] = y_[i] + step * CheckDirection(i) * scale[i];
    ++rhs_evals_;
    if (system_.rhs(t_, yp, fp, system_.data) != 0) return CV_RHSFUNC_FAIL;
    SlidingField(yp, f0);
    for (int j = 0; j < n_; ++j) {
      if (!(std::abs(fp[j] - f0[j]) <= kAffineTolerance * std::max({1.0, std::abs(fp[j]), std::abs(b_[j])}))) {
        return fail("the sliding right-hand side differs from F- + alpha (F+ - F-)");
      }
    }
  }
  // The step bound of the affine segments for the faster side; ExpandSliding shortens a step
  // whose series does not converge within kMaxTerms (α's poles, where ṡ₊ = ṡ₋).
  double norm = 0.0;
  for (int j = 0; j < n_; ++j) {
    double plus = 0.0, minus = 0.0;
    for (int i = 0; i < n_; ++i) {
      plus += std::abs(m.a_plus[j][i]);
      minus += std::abs(a_[j][i]);
    }
    norm = std::max({norm, plus, minus});
  }
  h_max_ = norm > 0.0 ? 0.5 / norm : std::numeric_limits<double>::infinity();
  if (options_.max_step > 0.0) h_max_ = std::min(h_max_, options_.max_step);
  return 0;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::SlidingField(const double* y, double* f) const {
  const SlidingModel& m = sliding_model_;
  double d[kMaxSize] = {}, grad[kMaxSize] = {}, fp[kMaxSize] = {}, fm[kMaxSize] = {};
  double s = m.s0;
  for (int i = 0; i < n_; ++i) d[i] = y[i] - m.center[i];
  for (int i = 0; i < n_; ++i) {
    grad[i] = m.grad[i];
    for (int j = 0; j < n_; ++j) grad[i] += m.hessian[i][j] * d[j];
    s += (m.grad[i] + 0.5 * (grad[i] - m.grad[i])) * d[i];
    fp[i] = m.b_plus[i];
    fm[i] = b_[i];
    for (int j = 0; j < n_; ++j) {
      fp[i] += m.a_plus[i][j] * y[j];
      fm[i] += a_[i][j] * y[j];
    }
  }
  double rate_plus = 0.0, rate_minus = 0.0;
  for (int i = 0; i < n_; ++i) {
    rate_plus += grad[i] * fp[i];
    rate_minus += grad[i] * fm[i];
  }
  const double alpha = (-m.stabilization * s - rate_minus) / (rate_plus - rate_minus);
  for (int i = 0; i < n_; ++i) f[i] = fm[i] + alpha * (fp[i] - fm[i]);
}

// The series of the sliding solution at (t_, y_), order by order. With d = y − center,
// G = ∇s(y) = grad + H d, P = F₊(y), M = F₋(y) and the coefficients X_k of a series X:
//   s_k = [k=0] s(y0) + gradᵀ d_k + ½ Σ_{i+j=k} d_iᵀ H d_j,   G_k = [k=0] grad + H d_k,
//   N_k = −k_s s_k − Σ G_i·M_j,   D_k = Σ G_i·(P_j − M_j),   (i + j = k)
//   α_k = (N_k − Σ_{j=1..k} D_j α_{k−j}) / D_0,   F_k = M_k + Σ_{i+j=k} α_i (P_j − M_j),
//   c_{k+1} = F_k / (k + 1).
// Terms are added until two in a row are negligible at h, as in Expand; when kMaxTerms is not
// enough h is halved (the coefficients do not depend on h). Returns the step it allows, 0 when
// the series is not finite.
template <int kMaxSize>
double BasicAffineFlowIntegrator<kMaxSize>::ExpandSliding(double h) {
  constexpr int kShortenAt = 24;  // terms after which a step that has not converged is shortened
  const SlidingModel& m = sliding_model_;
  double d0[kMaxSize];                // d_0 = c_0 − center (d_k = c_k for k ≥ 1)
  double hd[kMaxTerms][kMaxSize];     // H d_k
  double grad[kMaxTerms][kMaxSize];   // G_k
  double minus[kMaxTerms][kMaxSize];  // M_k
  double delta[kMaxTerms][kMaxSize];  // P_k − M_k
  double alpha[kMaxTerms], spread[kMaxTerms];
  double (*c)[kMaxSize] = coefficients_;
  std::copy(y_, y_ + kMaxSize, c[0]);
  for (int i = 0; i < kMaxSize; ++i) d0[i] = i < n_ ? c[0][i] - m.center[i] : 0.0;
  // Expand's stopping rule, kept as the terms come: two negligible in a row at h.
  double largest = 0.0, power = 1.0;
  int small_in_a_row = 0, terms = 0;
  auto size_of = [&](int t) {
    double size = 0.0;
    for (int i = 0; i < kMaxSize; ++i) size = std::max(size, std::abs(c[t][i]));
    return size;
  };
  auto add_term = [&](int t) {  // c_t at h; power = h^t
    const double term = size_of(t) * power;
    largest = std::max(largest, term);
    small_in_a_row = t >= 2 && term <= 0.25 * kEps * largest ? small_in_a_row + 1 : 0;
    return small_in_a_row == 2;
  };
  auto rescan = [&](int count) {  // the rule from c_0 for a new h over `count` terms
    largest = 0.0;
    power = 1.0;
    small_in_a_row = 0;
    for (int t = 0; t < count; ++t) {
      if (t > 0) power *= h;
      if (add_term(t)) return t + 1;
    }
    return 0;
  };
  add_term(0);
  const double floor = std::max(size_of(0), 1e-300);
  for (int k = 0; k + 1 < kMaxTerms; ++k) {
    const double* d = k == 0 ? d0 : c[k];
    double s = k == 0 ? m.s0 : 0.0;
    for (int i = 0; i < kMaxSize; ++i) {
      double sum = 0.0, p = k == 0 ? m.b_plus[i] : 0.0, q = k == 0 ? b_[i] : 0.0;
      for (int j = 0; j < kMaxSize; ++j) {
        sum += m.hessian[i][j] * d[j];
        p += m.a_plus[i][j] * c[k][j];
        q += a_[i][j] * c[k][j];
      }
      hd[k][i] = sum;
      grad[k][i] = (k == 0 ? m.grad[i] : 0.0) + sum;
      minus[k][i] = q;
      delta[k][i] = p - q;
      s += m.grad[i] * d[i];
    }
    // ½ Σ_{a+b=k} d_aᵀ H d_b (H symmetric): each pair once, the middle one halved.
    for (int a = 0; 2 * a <= k; ++a) {
      const double* da = a == 0 ? d0 : c[a];
      double dot = 0.0;
      for (int i = 0; i < kMaxSize; ++i) dot += da[i] * hd[k - a][i];
      s += 2 * a == k ? 0.5 * dot : dot;
    }
    double rate_minus = 0.0;
    spread[k] = 0.0;
    for (int a = 0; a <= k; ++a) {
      for (int i = 0; i < kMaxSize; ++i) {
        rate_minus += grad[k - a][i] * minus[a][i];
        spread[k] += grad[k - a][i] * delta[a][i];
      }
    }
    double numerator = -m.stabilization * s - rate_minus;
    for (int j = 1; j <= k; ++j) numerator -= spread[j] * alpha[k - j];
    alpha[k] = numerator / spread[0];
    const double inverse = 1.0 / (k + 1);
    for (int i = 0; i < kMaxSize; ++i) {
      double f = minus[k][i];
      for (int a = 0; a <= k; ++a) f += alpha[a] * delta[k - a][i];
      c[k + 1][i] = f * inverse;
    }
    if (!std::isfinite(size_of(k + 1))) return 0.0;  // α's denominator vanished: no series
    power *= h;
    if (add_term(k + 1)) {
      terms = k + 2;
      break;
    }
    // Not converged by kShortenAt terms (α's poles are near): the step that makes the last two
    // negligible, |c_j| h^j ≤ ε/4 · |c_0|, on the same coefficients, instead of more terms.
    if (k + 2 == kShortenAt) {
      double shorter = h;
      for (const int j : {k, k + 1}) {
        const double size_j = size_of(j);
        if (size_j > 0.0) shorter = std::min(shorter, std::pow(0.25 * kEps * floor / size_j, 1.0 / j));
      }
      if (shorter < h) {
        h = shorter;
        terms = rescan(k + 2);
        if (terms > 0) break;
      }
    }
  }
  // Not converged within kMaxTerms at h: shorter steps on the same coefficients.
  while (terms == 0) {
    h *= 0.5;
    terms = rescan(kMaxTerms);
  }
  num_terms_ = terms;
  t_step_ = t_;
  h_step_ = h;
  return h;
}

template int BasicAffineFlowIntegrator<4>::FitSlidingField();
template void BasicAffineFlowIntegrator<4>::SlidingField(const double*, double*) const;
template double BasicAffineFlowIntegrator<4>::ExpandSliding(double);
template int BasicAffineFlowIntegrator<16>::FitSlidingField();
template void BasicAffineFlowIntegrator<16>::SlidingField(const double*, double*) const;
template double BasicAffineFlowIntegrator<16>::ExpandSliding(double);

}  // namespace hytrack
