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
// checked there: F± at a further state and a later time as Linearize checks F (LinearizeField),
// s by the root functions' own quadratic fit and verification (ProbeModels, FitModel), and the
// assembled F against the run's own sliding right-hand side at y0 and at a further state. A failure is reported by the next Step, and SimulationRun integrates
// that segment with CVODE instead.

namespace hytrack {

using namespace affine_flow;

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::FitSlidingField() {
  SlidingModel& m = sliding_model_;
  m.stabilization = system_.sliding_stabilization;
  auto fail = [this](const char* what) {
    std::ostringstream text;
    text.precision(17);
    text << "method affine: the sliding field at t = " << t_ << " is not built from affine "
         << "fields and a quadratic surface (" << what << ")";
    error_ = text.str();
    return CV_ILL_INPUT;
  };
  // F₊ into a_plus, b_plus and F₋ into a_, b_, each checked as Linearize checks F.
  int flag = LinearizeField(+1, m.a_plus, m.b_plus);
  if (flag == 0) flag = LinearizeField(-1, a_, b_);
  if (flag != 0) return flag;
  // s fitted and verified as the root functions are (FitRootModels), around y_.
  double scale[kMaxSize], d[kMaxSize], s0 = 0.0;
  for (int i = 0; i < n_; ++i) scale[i] = std::max(1.0, std::abs(y_[i]));
  if (system_.surface(t_, y_, &s0, system_.data) != 0) return CV_RTFUNC_FAIL;
  flag = ProbeModels(true, 1, y_, scale, d);
  if (flag != 0) return flag;
  m.surface = RootModel();
  FitModel(0, 1, s0, scale, d, &m.surface);
  if (!m.surface.fitted) return fail("s is not quadratic");
  std::copy(y_, y_ + n_, m.center);
  // The assembled field against the run's own sliding right-hand side, at y0 and nearby.
  double yp[kMaxSize], f[kMaxSize], model[kMaxSize];
  for (const double step : {0.0, 1e-3}) {
    for (int i = 0; i < n_; ++i) yp[i] = y_[i] + step * CheckDirection(i) * scale[i];
    flag = Field(0, t_, yp, f);
    if (flag != 0) return flag;
    SlidingField(yp, model);
    for (int j = 0; j < n_; ++j) {
      if (!(std::abs(f[j] - model[j]) <= kAffineTolerance * std::max({1.0, std::abs(f[j]), std::abs(b_[j])}))) {
        return fail("the sliding right-hand side differs from F- + alpha (F+ - F-)");
      }
    }
  }
  // The step bound of the affine segments for the faster side; ExpandSliding shortens a step
  // whose series does not converge soon enough (α's poles, where ṡ₊ = ṡ₋).
  return BoundStep();
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::SlidingField(const double* y, double* f) const {
  const SlidingModel& m = sliding_model_;
  double d[kMaxSize] = {}, fp[kMaxSize] = {}, fm[kMaxSize] = {};
  for (int i = 0; i < n_; ++i) d[i] = y[i] - m.center[i];
  RootModel at_y = m.surface;  // ∇s at y
  at_y.MoveGradient(d, n_);
  const double s = m.surface.At(d, n_);
  double rate_plus = 0.0, rate_minus = 0.0;
  for (int i = 0; i < n_; ++i) {
    fp[i] = m.b_plus[i];
    fm[i] = b_[i];
    for (int j = 0; j < n_; ++j) {
      fp[i] += m.a_plus[i][j] * y[j];
      fm[i] += a_[i][j] * y[j];
    }
    rate_plus += at_y.grad[i] * fp[i];
    rate_minus += at_y.grad[i] * fm[i];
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
    double s = k == 0 ? m.surface.g0 : 0.0;
    for (int i = 0; i < kMaxSize; ++i) {
      double sum = 0.0, p = k == 0 ? m.b_plus[i] : 0.0, q = k == 0 ? b_[i] : 0.0;
      for (int j = 0; j < kMaxSize; ++j) {
        sum += m.surface.hessian[i][j] * d[j];
        p += m.a_plus[i][j] * c[k][j];
        q += a_[i][j] * c[k][j];
      }
      hd[k][i] = sum;
      grad[k][i] = (k == 0 ? m.surface.grad[i] : 0.0) + sum;
      minus[k][i] = q;
      delta[k][i] = p - q;
      s += m.surface.grad[i] * d[i];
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
