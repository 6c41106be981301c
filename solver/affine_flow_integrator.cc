#include "hytrack/solver/affine_flow_integrator.h"

#include "hytrack/solver/event_coincidence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <cvode/cvode.h>

#include "hytrack/solver/affine_flow_probes.h"
#include "hytrack/solver/polynomial_sign.h"

namespace hytrack {

using namespace affine_flow;

template <int kMaxSize>
BasicAffineFlowIntegrator<kMaxSize>::BasicAffineFlowIntegrator(const SegmentSystem& system,
                                           const SimulatorOptions& options)
    : system_(system),
      options_(options),
      n_(system.size),
      num_roots_(static_cast<int>(system.root_directions.size())),
      sliding_(system.side_rhs != nullptr && system.surface != nullptr),
      models_(num_roots_),
      stashed_(num_roots_),
      stash_center_(num_roots_),
      have_stash_(num_roots_, 0),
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

// F of the segment (side 0), or while sliding the field F₊ or F₋ of a side (+1, −1); counted.
template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Field(int side, double t, const double* y, double* f) {
  ++rhs_evals_;
  const int flag = side == 0 ? system_.rhs(t, y, f, system_.data)
                             : system_.side_rhs(t, y, side, f, system_.data);
  return flag != 0 ? CV_RHSFUNC_FAIL : 0;
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::Linearize() {
  const int flag = LinearizeField(0, a_, b_);
  return flag != 0 ? flag : BoundStep();
}

// a, b of the field `side` at (t_, y_) from n + 1 evaluations, and the checks: the field at a
// further state, and at a later time, against a y + b.
template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::LinearizeField(int side, double (*a)[kMaxSize], double* b) {
  double f0[kMaxSize], yp[kMaxSize], fp[kMaxSize], scale[kMaxSize];
  int flag = Field(side, t_, y_, f0);
  if (flag != 0) return flag;
  for (int i = 0; i < n_; ++i) {
    scale[i] = std::max(1.0, std::abs(y_[i]));
    std::copy(y_, y_ + n_, yp);
    yp[i] += scale[i];
    flag = Field(side, t_, yp, fp);
    if (flag != 0) return flag;
    for (int j = 0; j < n_; ++j) a[j][i] = (fp[j] - f0[j]) / scale[i];
  }
  for (int j = 0; j < n_; ++j) {
    b[j] = f0[j];
    for (int i = 0; i < n_; ++i) b[j] -= a[j][i] * y_[i];
  }
  for (int i = 0; i < n_; ++i) yp[i] = y_[i] + CheckDirection(i) * scale[i];
  flag = CheckAffine(side, a, b, t_, yp, f0, scale, "affine in the state");
  if (flag != 0) return flag;
  return CheckAffine(side, a, b, t_ + 0.5 * std::min(1.0, stop_time_ - t_), y_, f0, scale, "constant in time");
}

// The field `side` at (t, y) against a y + b, to kAffineTolerance of the terms' size (f0: the
// field where a, b were found; scale: the probes' sizes).
template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::CheckAffine(int side, const double (*a)[kMaxSize], const double* b,
                                                     double t, const double* y, const double* f0,
                                                     const double* scale, const char* what) {
  double f[kMaxSize];
  const int flag = Field(side, t, y, f);
  if (flag != 0) return flag;
  for (int j = 0; j < n_; ++j) {
    double predicted = b[j], size = std::abs(b[j]) + std::abs(f0 != nullptr ? f0[j] : f[j]);
    for (int i = 0; i < n_; ++i) {
      predicted += a[j][i] * y[i];
      size += std::abs(a[j][i]) * scale[i];
    }
    if (std::abs(f[j] - predicted) > kAffineTolerance * std::max(size, 1.0)) {
      std::ostringstream m;
      m.precision(17);
      m << "method affine: the " << (side == 0 ? "right-hand side" : side > 0 ? "field F+" : "field F-")
        << " is not " << what << " at t = " << t_ << ": component " << j << " is " << f[j]
        << " where the affine fit gives " << predicted << " (use adams or bdf for this model)";
      error_ = m.str();
      return CV_ILL_INPUT;
    }
  }
  return 0;
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::BoundStep() {
  // Step bound: ‖A h‖∞ ≤ 1/2, so the terms of the series fall at least like 2^-k / k! (while
  // sliding, for the faster of the two sides' fields).
  auto row_sum_norm = [this](const double (*a)[kMaxSize]) {
    double norm = 0.0;
    for (int j = 0; j < n_; ++j) {
      double row = 0.0;
      for (int i = 0; i < n_; ++i) row += std::abs(a[j][i]);
      norm = std::max(norm, row);
    }
    return norm;
  };
  double norm = row_sum_norm(a_);
  if (sliding_) norm = std::max(norm, row_sum_norm(sliding_model_.a_plus));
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
  stop_window_ = 0.0;
  std::copy(y, y + n_, y_);
  error_.clear();
  // Until the first step the dense output is the initial state.
  t_step_ = t_;
  h_step_ = 0.0;
  num_terms_ = 1;
  std::copy(y_, y_ + n_, coefficients_[0]);
  SegmentMemo* memo = sliding_ ? nullptr : FindMemo();
  const bool field_kept = memo != nullptr && FieldFromMemo(*memo);
  pending_flag_ = sliding_ ? FitSlidingField() : field_kept ? BoundStep() : Linearize();
  if (pending_flag_ == 0) pending_flag_ = Roots(t_, y_, g_lo_.data());
  const bool models_kept = pending_flag_ == 0 && memo != nullptr && ModelsFromMemo(*memo);
  if (pending_flag_ == 0 && !models_kept) pending_flag_ = FitRootModels();
  if (pending_flag_ == 0 && !key_.empty() && !(field_kept && models_kept)) Remember(memo);
  key_.clear();
  live_.clear();
  for (int i = 0; i < num_roots_; ++i) {
    if (!ignored_[i]) live_.push_back(i);
  }
  if (pending_flag_ == 0) {
    std::fill(active_.begin(), active_.end(), 1);
    Activate(g_lo_.data());
  }
  fresh_ = true;
}

template <int kMaxSize>
typename BasicAffineFlowIntegrator<kMaxSize>::SegmentMemo* BasicAffineFlowIntegrator<kMaxSize>::FindMemo() {
  if (key_.empty()) return nullptr;
  for (SegmentMemo& memo : memos_) {
    if (memo.key == key_) return &memo;
  }
  return nullptr;
}

// The same F as at the memo's restart (the key says so): A and b as found there, checked by one
// evaluation of F at the new state. A failed check falls back to Linearize, which finds A and b
// anew and reports a model that is not affine.
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::FieldFromMemo(const SegmentMemo& memo) {
  std::copy(&memo.a[0][0], &memo.a[0][0] + kMaxSize * kMaxSize, &a_[0][0]);
  std::copy(memo.b, memo.b + kMaxSize, b_);
  double scale[kMaxSize];
  for (int i = 0; i < n_; ++i) scale[i] = std::max(1.0, std::abs(y_[i]));
  if (CheckAffine(0, a_, b_, t_, y_, nullptr, scale, "affine in the state") != 0) {
    error_.clear();
    return false;
  }
  return true;
}

// The same root functions as at the memo's restart: its models, moved to the new centre as
// ReuseRootModels moves them, when each reproduces g at the new state.
template <int kMaxSize>
bool BasicAffineFlowIntegrator<kMaxSize>::ModelsFromMemo(const SegmentMemo& memo) {
  if (!memo.have_models || !options_.certify_roots) return false;
  const int m = num_roots_;
  double d[kMaxSize];
  for (int a = 0; a < n_; ++a) d[a] = y_[a] - memo.center[a];
  std::vector<double>& errors = fit_plus_;  // scratch
  errors.resize(m);
  for (int k = 0; k < m; ++k) {
    if (memo.ignored[k]) continue;
    const RootModel& model = memo.models[k];
    errors[k] = std::abs(model.At(d, n_) - g_lo_[k]);
    const double size = std::max({model.scale, std::abs(g_lo_[k]), 1e-300});
    if (!(errors[k] <= kAffineTolerance * size)) return false;
  }
  ignored_ = memo.ignored;
  for (int k = 0; k < m; ++k) {
    if (ignored_[k]) continue;  // not used: its model stays as it is
    RootModel& model = models_[k];
    model = memo.models[k];
    model.MoveGradient(d, n_);
    model.g0 = g_lo_[k];
    model.scale = std::max(model.scale, std::abs(g_lo_[k]));
    model.fit_error = std::max(model.fit_error, errors[k]);
  }
  all_fitted_ = true;
  have_models_ = true;
  std::copy(y_, y_ + n_, y0_);
  for (int i = 0; i < n_; ++i) probe_scale_[i] = std::max(1.0, std::abs(y_[i]));
  return true;
}

template <int kMaxSize>
void BasicAffineFlowIntegrator<kMaxSize>::Remember(SegmentMemo* memo) {
  if (memo == nullptr) {
    if (static_cast<int>(memos_.size()) < kMaxMemos) {
      memo = &memos_.emplace_back();
    } else {
      memo = &memos_[next_memo_];
      next_memo_ = (next_memo_ + 1) % kMaxMemos;
    }
    memo->key = key_;
  }
  std::copy(&a_[0][0], &a_[0][0] + kMaxSize * kMaxSize, &memo->a[0][0]);
  std::copy(b_, b_ + kMaxSize, memo->b);
  memo->have_models = options_.certify_roots && have_models_ && all_fitted_;
  if (memo->have_models) {
    memo->models = models_;
    memo->ignored = ignored_;
    std::copy(y0_, y0_ + kMaxSize, memo->center);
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
  bool to_stop = stop_time_ - t_ <= h_max_;
  double h = to_stop ? stop_time_ - t_ : h_max_;
  if (sliding_) {
    const double allowed = ExpandSliding(h);
    if (!(allowed > 0.0)) {
      std::ostringstream m;
      m.precision(17);
      m << "method affine: the sliding field's series is not finite at t = " << t_
        << " (the two sides' rates of the surface are equal there)";
      error_ = m.str();
      return CV_CONV_FAILURE;
    }
    if (allowed < h) {
      h = allowed;
      to_stop = false;
    }
  } else {
    Expand(h);
  }
  ++steps_;
  int flag = ActivateAhead(h);
  double lo = 0.0, hi = 0.0, y_hi[kMaxSize];
  bool crossed = false;
  if (flag == 0) flag = Sample(h, &lo, &hi, y_hi, &crossed);
  if (flag == 0 && !crossed && to_stop && stop_window_ > 0.0) {
    flag = SampleBeyondStop(h, &lo, &hi, y_hi, &crossed);
  }
  if (flag == 0 && crossed) flag = Refine(&lo, &hi, y_hi);
  if (flag != 0) return flag;

  if (crossed) {
    // The root is reported at the bracket's right end, where the function has crossed (CVODE
    // returns the same end), with every function that crosses in the final bracket.
    std::fill(found_.begin(), found_.end(), 0);
    for (const int i : live_) {
      found_[i] = Reportable(i, g_lo_[i], g_hi_[i]) ? (g_lo_[i] < g_hi_[i] ? 1 : -1) : 0;
    }
    // (A root in the stop window lies past the stop: SegmentIntegrator::SetStopWindow.)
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
  CopyState(y_, y);
  return crossed ? kStepRoot : (to_stop ? kStepStop : kStepTaken);
}

template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::ActivateAhead(double h) {
  bool any_inactive = false;
  for (const int i : live_) any_inactive = any_inactive || !active_[i];
  if (!any_inactive) return 0;
  // A function that is zero at the start takes its value just ahead along the flow (CVODE
  // probes the same way): after an impact x1 = 0, and a small bounce may end within the first
  // sample interval, so waiting for the first sample would miss the next impact.
  const double probe = std::min(h / kSamples, std::max(1600.0 * kEps * (std::abs(t_) + h), 1e-6 * h));
  double y_probe[kMaxSize];
  Evaluate(probe, y_probe);
  const int flag = Roots(t_ + probe, y_probe, g_mid_.data());
  if (flag != 0) return flag;
  for (const int i : live_) {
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
  const auto end = std::unique(points_.begin(), points_.end());
  // Points within Coincidence(t) of t are the same event time: a function's sign there is
  // rounding (a copy just put on the constraint by a jump, a switching function at its root),
  // not a crossing.
  const double smallest = Coincidence(t_);
  const int num_points = static_cast<int>(end - points_.begin());
  const int first = std::min(static_cast<int>(std::lower_bound(points_.begin(), end, smallest) - points_.begin()),
                             num_points - 1);  // h itself is always sampled

  *crossed = false;
  for (int s = first; s < num_points && !*crossed; ++s) {
    *lo = *hi;
    *hi = points_[s];
    Evaluate(*hi, y_hi);
    const int flag = Roots(t_ + *hi, y_hi, g_hi_.data());
    if (flag != 0) return flag;
    for (const int i : live_) {
      if (Reportable(i, g_lo_[i], g_hi_[i])) *crossed = true;
    }
    if (!*crossed) {
      // Functions that were zero become active once they leave zero (CVODE's rule).
      for (const int i : live_) {
        if (!active_[i] && g_hi_[i] != 0.0) active_[i] = 1;
      }
      g_lo_.swap(g_hi_);
    }
  }
  return 0;
}

// A root that crosses within the stop window after the stop is the stop's own event time: one
// more sample at the window's end finds it from this step's series (valid there: the window is
// a few dozen ulp), instead of a restart at the stop whose first step would find it again.
// y_hi keeps the state at the stop unless the window's sample crossed.
template <int kMaxSize>
int BasicAffineFlowIntegrator<kMaxSize>::SampleBeyondStop(double h, double* lo, double* hi,
                                                          double* y_hi, bool* crossed) {
  const double beyond = h + stop_window_;
  double y_beyond[kMaxSize];
  Evaluate(beyond, y_beyond);
  const int flag = Roots(t_ + beyond, y_beyond, g_mid_.data());
  if (flag != 0) return flag;
  for (const int i : live_) {
    if (Reportable(i, g_lo_[i], g_mid_[i])) *crossed = true;
  }
  if (*crossed) {
    *lo = h;
    *hi = beyond;
    g_hi_.swap(g_mid_);
    std::copy(y_beyond, y_beyond + n_, y_hi);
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
    for (const int i : live_) {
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
    for (const int i : live_) {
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
  CopyState(v, y);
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
