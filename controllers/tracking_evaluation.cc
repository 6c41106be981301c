#include "hytrack/controllers/tracking_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hytrack/controllers/error_measures.h"
#include "hytrack/controllers/lyapunov.h"
#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Least-squares slope of log(d) against t, negated: d ≈ C e^{−rate t}.
double FitDecayRate(const std::vector<ArcSample>& samples, const std::vector<double>& d,
                    double t_from) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    if (samples[k].kind != SampleKind::kGrid || samples[k].t < t_from || !(d[k] > 0.0)) continue;
    const double y = std::log(d[k]);
    n += 1;
    st += samples[k].t;
    sy += y;
    stt += samples[k].t * samples[k].t;
    sty += samples[k].t * y;
  }
  const double den = n * stt - st * st;
  if (n < 3 || den <= 0.0) return kNaN;
  return -(n * sty - st * sy) / den;
}

void MatchImpacts(TrackingEvaluation* ev) {
  const std::vector<double>& ref = ev->reference_impacts;
  const std::vector<double>& plant = ev->plant_impacts;
  std::vector<char> plant_used(plant.size(), 0);
  for (size_t k = 0; k < ref.size(); ++k) {
    ImpactPair pair;
    pair.reference_time = ref[k];
    pair.plant_time = kNaN;
    pair.mismatch = kNaN;
    size_t best = plant.size();
    for (size_t i = 0; i < plant.size(); ++i) {
      if (best == plant.size() || std::abs(plant[i] - ref[k]) < std::abs(plant[best] - ref[k])) {
        best = i;
      }
    }
    if (best < plant.size()) {
      pair.plant_time = plant[best];
      pair.mismatch = plant[best] - ref[k];
      // Half the distance to the neighbouring reference impacts bounds a sensible match.
      double window = std::numeric_limits<double>::infinity();
      if (k > 0) window = std::min(window, 0.5 * (ref[k] - ref[k - 1]));
      if (k + 1 < ref.size()) window = std::min(window, 0.5 * (ref[k + 1] - ref[k]));
      if (!std::isfinite(window)) window = 0.5 * std::abs(ref[k]);
      pair.matched = std::abs(pair.mismatch) < window;
      if (pair.matched) plant_used[best] = 1;
    }
    ev->missed_impacts += pair.matched ? 0 : 1;
    ev->impact_pairs.push_back(pair);
  }
  for (char used : plant_used) ev->extra_impacts += used ? 0 : 1;
}

}  // namespace

bool TrackingEvaluationOptions::IsValid(std::string* error) const {
  const char* kStruct = "TrackingEvaluationOptions";
  return CheckPositive(kStruct, "converged_ratio", converged_ratio, error) &&
         CheckNonNegative(kStruct, "rate_fit_start", rate_fit_start, error) &&
         (rate_fit_start < 1.0 ||
          Violation(kStruct, "rate_fit_start", FormatShortest(rate_fit_start),
                    "0 <= rate_fit_start < 1", error)) &&
         CheckNonNegative(kStruct, "lyapunov_floor", lyapunov_floor, error) &&
         CheckNonNegative(kStruct, "ultimate_window", ultimate_window, error);
}

TrackingEvaluation EvaluateTracking(const SimulationResult& result, double epsilon,
                                    const Eigen::Matrix2d& P,
                                    const TrackingEvaluationOptions& options) {
  ThrowIfInvalid(options);
  TrackingEvaluation ev;
  const std::vector<ArcSample>& samples = result.arc.samples;
  const size_t n = samples.size();
  ev.euclidean_error.resize(n);
  ev.d_eps.resize(n);
  ev.lyapunov.resize(n);
  for (size_t k = 0; k < n; ++k) {
    ev.euclidean_error[k] = EuclideanError(samples[k].r, samples[k].x);
    ev.d_eps[k] = DissipativeDistance(samples[k].r, samples[k].x, epsilon);
    ev.lyapunov[k] = TheoremTwoLyapunov(samples[k].r, samples[k].x, P, epsilon);
  }
  if (n == 0) return ev;
  ev.d_eps_initial = ev.d_eps.front();
  ev.d_eps_final = ev.d_eps.back();
  ev.d_eps_ultimate = ev.d_eps_final;
  ev.ultimate_window = options.ultimate_window;
  ev.ideal_implementation = options.ideal_implementation;
  const double window_start = samples.back().t - options.ultimate_window;
  for (size_t k = 0; k < n && options.ultimate_window > 0.0; ++k) {
    if (samples[k].t >= window_start) ev.d_eps_ultimate = std::max(ev.d_eps_ultimate, ev.d_eps[k]);
  }

  const double floor = options.lyapunov_floor * ev.lyapunov.front();
  ev.lyapunov_max_rise_flow = -std::numeric_limits<double>::infinity();
  ev.lyapunov_max_rise_jump = -std::numeric_limits<double>::infinity();
  ev.lyapunov_max_rise_sliding = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < n; ++k) {
    const ArcSample& a = samples[k];
    const ArcSample& b = samples[k + 1];
    const double v0 = ev.lyapunov[k];
    if (!(v0 >= floor) || v0 <= 0.0) continue;
    const double rise = (ev.lyapunov[k + 1] - v0) / v0;
    if (a.kind == SampleKind::kPreJump && b.kind == SampleKind::kPostJump) {
      ev.lyapunov_max_rise_jump = std::max(ev.lyapunov_max_rise_jump, rise);
    } else if (a.j_r == b.j_r && a.j_x == b.j_x && b.t > a.t) {
      ev.lyapunov_max_rise_flow = std::max(ev.lyapunov_max_rise_flow, rise);
      if (a.sliding() && b.sliding()) {
        ev.lyapunov_max_rise_sliding = std::max(ev.lyapunov_max_rise_sliding, rise);
      }
    }
  }
  if (!std::isfinite(ev.lyapunov_max_rise_flow)) ev.lyapunov_max_rise_flow = kNaN;
  if (!std::isfinite(ev.lyapunov_max_rise_jump)) ev.lyapunov_max_rise_jump = kNaN;
  if (!std::isfinite(ev.lyapunov_max_rise_sliding)) ev.lyapunov_max_rise_sliding = kNaN;

  const double t0 = samples.front().t;
  const double t1 = samples.back().t;
  ev.observed_rate = FitDecayRate(samples, ev.d_eps, t0 + options.rate_fit_start * (t1 - t0));
  ev.reference_impacts = result.arc.ReferenceImpactTimes();
  ev.plant_impacts = result.arc.PlantImpactTimes();
  MatchImpacts(&ev);
  ev.sticking = result.arc.StickingIntervals();
  ev.sliding = result.arc.SlidingIntervals();
  const bool stuck_at_end = !ev.sticking.empty() && ev.sticking.back().open();
  ev.converged = result.ReachedEnd() && !stuck_at_end &&
                 ev.d_eps_final <= options.converged_ratio * std::max(1.0, ev.d_eps_initial);
  return ev;
}

std::string TrackingEvaluation::Narrative(const SimulationResult& result) const {
  std::ostringstream s;
  s.precision(3);
  if (!result.ReachedEnd()) {
    s << "the run stopped early (" << ToString(result.status) << " at t = " << result.end_time
      << "): " << result.message << ". ";
  }
  const bool stuck_at_end = !sticking.empty() && sticking.back().open();
  if (stuck_at_end) {
    s << "the plant's impacts accumulated and it came to rest on the constraint at t = "
      << sticking.back().start << " and never lifted off; d_eps stays near " << d_eps_final
      << ".";
    return s.str();
  }
  if (!sticking.empty()) {
    s << "the plant stuck to the constraint " << sticking.size() << " time(s) and lifted off; ";
  }
  if (!sliding.empty()) {
    double total = 0.0;
    for (const SlidingInterval& i : sliding) total += (i.open() ? result.end_time : i.end) - i.start;
    s << "it slid on a switching surface " << sliding.size() << " time(s) for " << total
      << " s in all; ";
  }
  if (!ideal_implementation) {
    // Sampling, noise or saturation: d_eps need not go to zero; what holds is a bound.
    s << "d_eps went from " << d_eps_initial << " to " << d_eps_final
      << " and is ultimately bounded by " << d_eps_ultimate << " (max over the last "
      << ultimate_window << " s)";
    if (d_eps_ultimate <= 1e-2 * std::max(1.0, d_eps_initial)) s << ": it tracks";
    s << ".";
    return s.str();
  }
  if (converged) {
    s << "d_eps fell from " << d_eps_initial << " to " << d_eps_final;
    if (std::isfinite(observed_rate)) s << " (rate " << observed_rate << " /s)";
    double last = kNaN;
    for (const ImpactPair& p : impact_pairs) {
      if (p.matched) last = p.mismatch;
    }
    if (std::isfinite(last)) s << "; the last impact-time mismatch is " << last << " s";
    s << ".";
  } else {
    s << "no convergence: d_eps went from " << d_eps_initial << " to " << d_eps_final << " with "
      << missed_impacts << " missed and " << extra_impacts << " extra plant impacts.";
  }
  return s.str();
}

}  // namespace hytrack
