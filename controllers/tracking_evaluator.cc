#include "hytrack/controllers/tracking_evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kLastMatched = 3;

double NegInfToNaN(double v) { return std::isfinite(v) ? v : kNaN; }

}  // namespace

TrackingEvaluator::TrackingEvaluator(const TrackingYardstick& yardstick, const TrackingEvaluationOptions& options,
                                     double t0, double t_end)
    : yardstick_(yardstick),
      options_((ThrowIfInvalid(options), options)),
      fit_from_(t0 + options.rate_fit_start * (t_end - t0)),
      horizon_from_(t_end - options.horizon_tolerance * std::max(1.0, t_end - t0)),
      fit_to_(t_end),
      fit_grid_bins_(static_cast<std::size_t>(options.rate_fit_bins), {0.0, 0.0}),
      late_from_(t_end - options.ultimate_window),
      deferred_(!options.keep_series && !options.always_fit_rate) {
  if (deferred_) late_rows_.reserve(512);  // a sweep's last window: 300 grid rows and the jumps'
  ev_.ultimate_window = options.ultimate_window;
  ev_.ideal_implementation = options.ideal_implementation;
  ev_.list_cap = options.list_cap;
  ev_.lyapunov_max_rise_flow = -kInf;
  ev_.lyapunov_max_rise_jump = -kInf;
  ev_.lyapunov_max_rise_sliding = -kInf;
  ev_.max_matched_mismatch = kNaN;
}

double TrackingEvaluator::SquaredDistance(const ArcSample& s) const {
  const TrackingErrorMeasure& d = *yardstick_.distance;
  if (d.scalar()) return d.SquaredDistanceOfScalars(s.r_q(0), s.r_v(0), s.q(0), s.v(0));  // (5), n = 1
  return d.SquaredDistance(s.r_q, s.r_v, s.q, s.v);                                      // (5)
}

void TrackingEvaluator::Remember(const ArcSample& s) {
  previous_.t = s.t;
  previous_.j_r = s.j_r;
  previous_.j_x = s.j_x;
  previous_.kind = s.kind;
  previous_.sliding = s.sliding();
  previous_.state = s;
}

double TrackingEvaluator::Euclidean(const ExtendedState& s) const {
  return std::sqrt((s.q - s.r_q).squaredNorm() + (s.v - s.r_v).squaredNorm());
}

const RowMeasures& TrackingEvaluator::last() const {
  if (euclidean_stale_) {
    last_.euclidean = previous_has_reference_ ? Euclidean(previous_.state) : kNaN;
    euclidean_stale_ = false;
  }
  if (d_eps_stale_) {
    last_.d_eps = std::sqrt(late_rows_.back().squared);
    d_eps_stale_ = false;
  }
  return last_;
}

void TrackingEvaluator::OnSample(const ArcSample& s) {
  if (!s.has_reference() || !yardstick_.distance) {  // the plant alone: nothing to track
    last_ = RowMeasures{kNaN, kNaN, kNaN};
    euclidean_stale_ = d_eps_stale_ = false;
    if (options_.keep_series) {
      ev_.euclidean_error.push_back(kNaN);
      ev_.d_eps.push_back(kNaN);
      ev_.lyapunov.push_back(kNaN);
    }
    if (ev_.rows == 0) ev_.d_eps_initial = ev_.e_euclid_initial = kNaN;
    ev_.d_eps_final = ev_.e_euclid_final = kNaN;
    Remember(s);
    previous_has_reference_ = false;
    ++ev_.rows;
    return;
  }
  // A streamed sweep row needs d_ε and V of every row, |x − r| of none: it is computed when asked.
  euclidean_stale_ = !options_.keep_series;
  if (options_.keep_series) last_.euclidean = Euclidean(s);
  const double squared = SquaredDistance(s);
  const bool late = s.t >= late_from_;
  d_eps_stale_ = late && deferred_ && ev_.rows > 0;  // its root when asked (last(), Finish)
  if (!d_eps_stale_) last_.d_eps = std::sqrt(squared);
  last_.lyapunov = options_.lyapunov && yardstick_.lyapunov
                       ? yardstick_.lyapunov->TheoremTwoLyapunov(s.r_q, s.r_v, s.q, s.v)
                       : 0.0;
  if (options_.keep_series) {
    ev_.euclidean_error.push_back(last_.euclidean);
    ev_.d_eps.push_back(last_.d_eps);
    ev_.lyapunov.push_back(last_.lyapunov);
  }
  if (ev_.rows == 0) {
    ev_.d_eps_initial = last_.d_eps;
    ev_.e_euclid_initial = Euclidean(s);
    floor_ = options_.lyapunov_floor * last_.lyapunov;
  } else if (options_.lyapunov && previous_v_ >= floor_ && previous_v_ > 0.0) {
    // The relative rise of V from the previous row: across a jump, or along one flow interval.
    const PreviousRow& a = previous_;
    const double rise = (last_.lyapunov - previous_v_) / previous_v_;
    if (a.kind == SampleKind::kPreJump && s.kind == SampleKind::kPostJump) {
      ev_.lyapunov_max_rise_jump = std::max(ev_.lyapunov_max_rise_jump, rise);
    } else if (a.j_r == s.j_r && a.j_x == s.j_x && s.t > a.t) {
      ev_.lyapunov_max_rise_flow = std::max(ev_.lyapunov_max_rise_flow, rise);
      if (a.sliding && s.sliding()) {
        ev_.lyapunov_max_rise_sliding = std::max(ev_.lyapunov_max_rise_sliding, rise);
      }
    }
  }
  const bool grid = s.kind == SampleKind::kGrid;
  if (late) {
    late_rows_.push_back(LateRow{s.t, squared, grid});
    AddToFit(s.t, squared, grid);
  } else {
    AddToFit(s.t, squared, grid);
    // A row older than ultimate_window before this one can never be in the final window.
    while (!window_max_.empty() && window_max_.back().second <= last_.d_eps) window_max_.pop_back();
    window_max_.emplace_back(s.t, last_.d_eps);
    while (window_max_.front().first < s.t - options_.ultimate_window) window_max_.pop_front();
  }
  if (!d_eps_stale_) ev_.d_eps_final = last_.d_eps;
  Remember(s);
  previous_has_reference_ = true;
  previous_v_ = last_.lyapunov;
  ++ev_.rows;
}

// The fit's rows: those at the jumps, which do not depend on the output grid (a sweep's rows,
// which record no grid there, and a single run give the same rate), every `fit_stride_`-th of
// them so that at most 2 kFitRows are kept however long the run; and, for a run with too few
// jumps, the largest d_ε² of the grid rows in each of rate_fit_bins bins.
void TrackingEvaluator::AddToFit(double t, double squared, bool grid) {
  if (t < fit_from_ || !(squared > 0.0) || !(fit_to_ > fit_from_)) return;
  if (grid) {
    const double n = static_cast<double>(fit_grid_bins_.size());
    const std::size_t k = static_cast<std::size_t>(std::min(n - 1.0, std::floor((t - fit_from_) / (fit_to_ - fit_from_) * n)));
    if (squared > fit_grid_bins_[k].second) fit_grid_bins_[k] = {t, squared};
    return;
  }
  if (fit_seen_++ % fit_stride_ != 0) return;
  fit_rows_.emplace_back(t, squared);
  if (fit_rows_.size() == 2 * kFitRows) {  // keep every other row, and from now on every 2·stride-th
    for (std::size_t k = 0; 2 * k < fit_rows_.size(); ++k) fit_rows_[k] = fit_rows_[2 * k];
    fit_rows_.resize(kFitRows);
    fit_stride_ *= 2;
  }
}

// The Theil–Sen slope of log d_ε against t over the fit's rows: the median of the slopes between
// every two of them. The bumps that impact-time mismatches put on d_ε (a late impact opens a gap
// that the next one closes) move a minority of the slopes, so the median reads through them
// where a least-squares line would not (up to about 29 % of the rows can be off). Rows below the
// integration's noise floor, 1e-8 · max(1, d_ε(0)) (d_ε is resolved to about 1e-9 at
// rtol = atol = 1e-10), say nothing about the decay and are left out. NaN with fewer than three.
double TrackingEvaluator::FitRate() const {
  const double floor = 1e-8 * std::max(1.0, ev_.d_eps_initial);
  std::vector<std::pair<double, double>> points;
  auto add = [&](double t, double squared) {
    if (squared > floor * floor) points.emplace_back(t, 0.5 * std::log(squared));
  };
  for (const auto& [t, squared] : fit_rows_) add(t, squared);
  if (points.size() < 3) {  // few jumps: the grid's envelope
    points.clear();
    for (const auto& [t, squared] : fit_grid_bins_) add(t, squared);
  }
  if (points.size() < 3) return kNaN;
  std::vector<double> slopes;
  slopes.reserve(points.size() * (points.size() - 1) / 2);
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      if (points[j].first > points[i].first) {
        slopes.push_back((points[j].second - points[i].second) / (points[j].first - points[i].first));
      }
    }
  }
  if (slopes.empty()) return kNaN;
  const std::size_t mid = slopes.size() / 2;
  std::nth_element(slopes.begin(), slopes.begin() + static_cast<std::ptrdiff_t>(mid), slopes.end());
  double median = slopes[mid];
  if (slopes.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(slopes.begin(), slopes.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return -median;
}

// The largest d_ε of the late rows at or after `from`: the root of the largest square (sqrt is
// monotone and correctly rounded: the same number as the largest root).
double TrackingEvaluator::LateMax(double from) const {
  double largest = 0.0;
  for (const LateRow& row : late_rows_) {
    if (row.t >= from) largest = std::max(largest, row.squared);
  }
  return std::sqrt(largest);
}

void TrackingEvaluator::OnEvent(const HybridEvent& e) {
  switch (e.kind) {
    case EventKind::kImpact:
      // Decided by rounding; horizon_tolerance = 0 turns the rule off (every impact counts).
      if (options_.horizon_tolerance > 0.0 && e.t > horizon_from_) {
        if (e.copy == EventCopy::kPlant || e.copy == EventCopy::kBoth) ++ev_.plant_impacts_at_horizon;
        if (e.copy == EventCopy::kReference || e.copy == EventCopy::kBoth) ++ev_.reference_impacts_at_horizon;
        break;
      }
      // A simultaneous impact: the plant's first, so that it is the reference's "at or before".
      if (e.copy == EventCopy::kPlant || e.copy == EventCopy::kBoth) AddPlantImpact(e.t);
      if (e.copy == EventCopy::kReference || e.copy == EventCopy::kBoth) AddReferenceImpact(e.t);
      break;
    case EventKind::kStick:
      ev_.last_sticking = {e.value, -1.0};
      ++ev_.sticking_count;
      Keep(&ev_.sticking, ev_.last_sticking);
      break;
    case EventKind::kLiftOff:
      if (ev_.sticking_count > 0 && ev_.last_sticking.open()) {
        ev_.last_sticking.end = e.t;
        if (ev_.sticking_count <= options_.list_cap) ev_.sticking.back().end = e.t;
      }
      break;
    case EventKind::kSlidingStart: {
      const SlidingInfo& si = e.sliding;
      ++ev_.sliding_count;
      Keep(&ev_.sliding, SlidingInterval{e.t, -1.0, si.function, si.mode_positive,
                                         si.mode_negative, si, SlidingInfo()});
      last_sliding_start_ = e.t;
      sliding_open_ = true;
      break;
    }
    case EventKind::kSlidingEnd:
      if (sliding_open_) {
        sliding_open_ = false;
        if (e.t - last_sliding_start_ <= ShortestSlidingMotion(e.t)) {
          // Rounding at a switching function's root, not a motion on the surface (hybrid_arc.h).
          if (ev_.sliding_count <= options_.list_cap) ev_.sliding.pop_back();
          --ev_.sliding_count;
          break;
        }
        ev_.sliding_time += e.t - last_sliding_start_;
        if (ev_.sliding_count <= options_.list_cap) {
          ev_.sliding.back().end = e.t;
          ev_.sliding.back().exit = e.sliding;
        }
      }
      break;
    default:
      break;
  }
}

void TrackingEvaluator::AddPlantImpact(double t) {
  ++ev_.plant_impact_count;
  Keep(&ev_.plant_impacts, t);
  last_plant_ = t;
  for (PendingReference& p : pending_) {
    if (std::isnan(p.after)) p.after = t;
  }
  Settle(false);
}

void TrackingEvaluator::AddReferenceImpact(double t) {
  PendingReference p;
  p.index = ev_.reference_impact_count;
  p.t = t;
  p.before = ev_.plant_impact_count > 0 ? last_plant_ : kNaN;
  p.after = kNaN;
  p.window_prev = p.index > 0 ? 0.5 * (t - last_reference_) : kInf;
  p.window_next = kInf;
  if (!pending_.empty() && !pending_.back().next_known) {
    pending_.back().next_known = true;
    pending_.back().window_next = 0.5 * (t - pending_.back().t);
  }
  ++ev_.reference_impact_count;
  Keep(&ev_.reference_impacts, t);
  last_reference_ = t;
  pending_.push_back(p);
  Settle(false);
}

bool TrackingEvaluator::Ready(const PendingReference& p) const {
  // A listed pair waits for its nearest plant impact, which may come after the next reference
  // impact; an unlisted one only needs to know whether it is matched, which the next reference
  // impact decides (a later plant impact is then farther than the window).
  return p.next_known && (p.index >= options_.list_cap || !std::isnan(p.after));
}

void TrackingEvaluator::Settle(bool finished) {
  if (finished) {
    const bool single = ev_.reference_impact_count == 1;
    for (const PendingReference& p : pending_) SettleOne(p, single);
    pending_.clear();
    return;
  }
  // What stays pending is a run of listed impacts that no plant impact has followed yet, then
  // the last reference impact: after a plant impact the whole front run is ready, after a
  // reference impact at most the one before it. So the work per impact is O(1) amortized,
  // also when the plant never impacts again.
  while (!pending_.empty() && Ready(pending_.front())) {
    SettleOne(pending_.front(), false);
    pending_.pop_front();
  }
  if (pending_.size() >= 2 && Ready(pending_[pending_.size() - 2])) {
    SettleOne(pending_[pending_.size() - 2], false);
    pending_.erase(pending_.end() - 2);
  }
}

void TrackingEvaluator::SettleOne(const PendingReference& p, bool single) {
  ImpactPair pair;
  pair.reference_time = p.t;
  pair.plant_time = kNaN;
  pair.mismatch = kNaN;
  // The nearest plant impact; on a tie the earlier one (the batch rule's first index).
  const bool has_before = !std::isnan(p.before), has_after = !std::isnan(p.after);
  if (has_before && (!has_after || p.t - p.before <= p.after - p.t)) {
    pair.plant_time = p.before;
  } else if (has_after) {
    pair.plant_time = p.after;
  }
  if (!std::isnan(pair.plant_time)) {
    pair.mismatch = pair.plant_time - p.t;
    double window = std::min(p.window_prev, p.window_next);
    if (single) window = 0.5 * std::abs(p.t);
    pair.matched = std::abs(pair.mismatch) < window;
  }
  if (pair.matched) {
    ++matched_;
    ev_.last_matched.push_back(pair);
    if (ev_.last_matched.size() > kLastMatched) ev_.last_matched.erase(ev_.last_matched.begin());
    ev_.max_matched_mismatch = std::fmax(ev_.max_matched_mismatch, std::abs(pair.mismatch));
  } else {
    ++ev_.missed_impacts;
  }
  if (p.index < options_.list_cap) ev_.impact_pairs.push_back(pair);
}

TrackingEvaluation TrackingEvaluator::Finish(const SimulationResult& result) {
  Settle(true);
  ev_.extra_impacts = ev_.plant_impact_count - matched_;
  if (sliding_open_) ev_.sliding_time += result.end_time - last_sliding_start_;
  if (d_eps_stale_) ev_.d_eps_final = last().d_eps;
  if (ev_.rows > 0 && previous_has_reference_) ev_.e_euclid_final = last().euclidean;
  ev_.d_eps_ultimate = ev_.d_eps_final;
  if (ev_.rows > 0 && options_.ultimate_window > 0.0) {
    const double from = previous_.t - options_.ultimate_window;
    for (const auto& [t, d] : window_max_) {
      if (t >= from) ev_.d_eps_ultimate = std::max(ev_.d_eps_ultimate, d);
    }
    ev_.d_eps_ultimate = std::max(ev_.d_eps_ultimate, LateMax(from));
  }
  ev_.lyapunov_max_rise_flow = NegInfToNaN(ev_.lyapunov_max_rise_flow);
  ev_.lyapunov_max_rise_jump = NegInfToNaN(ev_.lyapunov_max_rise_jump);
  ev_.lyapunov_max_rise_sliding = NegInfToNaN(ev_.lyapunov_max_rise_sliding);
  if (ev_.rows > 0 && !previous_has_reference_) {  // the plant alone: no tracking to judge
    ev_.converged = false;
    ev_.observed_rate = kNaN;
    ev_.time_to_converge = kNaN;
    ev_.d_eps_ultimate = kNaN;
    ev_.verdict = "no_reference";
    return std::move(ev_);
  }
  const double target = options_.converged_ratio * std::max(1.0, ev_.d_eps_initial);
  ev_.converged = ev_.rows > 0 && result.ReachedEnd() && !ev_.StuckAtEnd() && ev_.d_eps_final <= target;
  const bool rate_decides = !ev_.converged && ev_.rows > 0 && result.ReachedEnd() && !ev_.StuckAtEnd();
  ev_.observed_rate = kNaN;
  if (options_.always_fit_rate || rate_decides) ev_.observed_rate = FitRate();
  ev_.time_to_converge = kNaN;
  if (ev_.converged) {
    ev_.verdict = "converged";
  } else if (ev_.rows == 0 || !result.ReachedEnd()) {
    ev_.verdict = "ended_early";
  } else if (ev_.StuckAtEnd()) {
    ev_.verdict = "stuck";
  } else if (std::isfinite(ev_.observed_rate) && ev_.observed_rate * (fit_to_ - fit_from_) >= std::log(2.0) &&
             ev_.d_eps_final < ev_.d_eps_initial) {
    // Decaying: at the fitted rate d_ε at least halves over the fit window.
    ev_.verdict = "converging";
    ev_.time_to_converge = result.end_time + std::log(ev_.d_eps_final / target) / ev_.observed_rate;
  } else {
    ev_.verdict = "not_converging";
  }
  return std::move(ev_);
}

}  // namespace hytrack
