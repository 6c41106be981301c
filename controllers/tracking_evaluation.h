#pragma once

/// @file
/// What a run says about tracking: the error measures along the arc, impact matching between the
/// copies, the behaviour of Theorem 2's V, convergence, and a sentence for people.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/tracking_error_measure.h"
#include "hytrack/solver/simulation_result.h"

namespace hytrack {

/// The same yardstick for every law of a comparison: d_ε (5) with the plant's ε, and Theorem 2's
/// V with the evaluation P (for n = 1 the paper's min(V_a, V_b) or min(V_a, V_c) of (11)).
struct TrackingYardstick {
  std::shared_ptr<const TrackingErrorMeasure> distance;
  /// The Lyapunov functions (11) with the evaluation P; its gains are not used.
  std::shared_ptr<const DissipativeTrackingLaw> lyapunov;

  /// For `model` with its own ε, linearised at q* (the reference's impact configuration), with
  /// P (2n × 2n). @throws std::invalid_argument when P or q* do not fit the model.
  static TrackingYardstick For(std::shared_ptr<const MechanicalModel> model, const Eigen::VectorXd& q_star,
                               const Eigen::MatrixXd& P);
};

/// How a run is judged (EvaluateTracking()).
struct TrackingEvaluationOptions {
  /// Converged when d_ε at the end ≤ converged_ratio · max(1, d_ε at the start) and the plant
  /// is not stuck at the end, with the run having reached its end.
  double converged_ratio = 1e-3;
  /// The decay rate of d_ε is fitted over the window [t0 + rate_fit_start · (t_end − t0),
  /// t_end], t_end the requested horizon (SimulationResult::requested_end): the Theil–Sen slope
  /// (the median of the slopes between every two rows) of log d_ε over the rows at the jumps in
  /// it, which do not depend on the output grid; robust to the bumps that impact-time
  /// mismatches put on d_ε. A run with fewer than three jumps there uses the largest d_ε of its
  /// grid rows in each of rate_fit_bins bins. Rows below 1e-8 · max(1, d_ε(0)), the
  /// integration's noise floor, are left out. At most 128 rows are kept (every k-th of a long
  /// run's), so a streamed run keeps a few numbers, no series.
  double rate_fit_start = 0.5;
  /// Bins of the rate fit's grid rows (for runs with few jumps), ≥ 3.
  int rate_fit_bins = 20;
  /// Relative rises of V are measured only where V ≥ lyapunov_floor · V(t0): below it V is at
  /// the level of the integration error.
  double lyapunov_floor = 1e-14;
  /// d_eps_ultimate is the largest d_ε over the last `ultimate_window` seconds of the run [s];
  /// 0 means d_ε at the end. ≥ 0.
  double ultimate_window = 0.0;
  /// False for a sampled, noisy or saturated implementation: the narrative then reports the
  /// ultimate bound rather than convergence of d_ε(t_end).
  bool ideal_implementation = true;
  /// The lists that grow with the run (impact times, impact pairs, sticking and sliding
  /// intervals) keep their first `list_cap` entries; the counts, maxima and last values stay
  /// exact beyond it (TrackingEvaluation::*_count, last_matched, max_matched_mismatch). ≥ 1.
  long list_cap = 10000;
  /// Keep d_ε, |x − r| and V per row (TrackingEvaluation::d_eps, …). False for a streamed run,
  /// whose rows are written as they come (TrackingEvaluator::last()).
  bool keep_series = true;
  /// Evaluate Theorem 2's V on every row and its largest relative rises
  /// (TrackingEvaluation::lyapunov_max_rise_*). False leaves them NaN (and V in the rows 0): a
  /// sweep, whose rows do not report them.
  bool lyapunov = true;
  /// Fit TrackingEvaluation::observed_rate for every run. False fits it only when the verdict
  /// needs it (a run that reached t_end neither converged nor stuck), NaN otherwise: a sweep,
  /// whose rows report the verdict and time_to_converge but no rate. The rows of the last
  /// ultimate_window then cost no square root each (the same numbers to the bit).
  bool always_fit_rate = true;
  /// Impacts of either copy later than t_end − horizon_tolerance · max(1 s, t_end − t0) are at
  /// the horizon: they are in the arc and the event log but not in the impact lists, counts and
  /// matching. Whether an impact that close to t_end falls before or after it is decided by the
  /// integration error (the integrated reference's phase drift, about 3e-8 s over the paper's
  /// 30 s), not by the dynamics, so one reference gives one impact list in a comparison and
  /// both copies are counted alike. ≥ 0; 0 counts every impact before t_end.
  double horizon_tolerance = 1e-6;

  /// Ratios in (0, 1), floor ≥ 0; the message names the field, its value and the rule.
  bool IsValid(std::string* error) const;
};

/// A reference impact and the plant impact nearest to it in time.
struct ImpactPair {
  double reference_time = 0.0;
  double plant_time = 0.0;  ///< NaN when the plant never impacts
  /// plant_time − reference_time [s]; NaN when there is no plant impact.
  double mismatch = 0.0;
  /// True when |mismatch| is below half the reference's interval to its neighbouring impacts.
  bool matched = false;
};

/// A run judged against the theory: errors per sample, impact matching, Theorem 2's V along
/// the arc, and the convergence verdict.
struct TrackingEvaluation {
  long rows = 0;  ///< rows of the arc evaluated
  // Per arc sample, in the arc's order (TrackingEvaluationOptions::keep_series).
  std::vector<double> euclidean_error;  ///< |x − r|
  std::vector<double> d_eps;            ///< d_ε (5) with the plant's ε
  std::vector<double> lyapunov;         ///< Theorem 2's V with the plant's ε and the given P

  double d_eps_initial = 0.0;
  double d_eps_final = 0.0;
  /// |x − r| over the stacked (q, v) at the first and the last row (NaN without a reference).
  double e_euclid_initial = 0.0;
  double e_euclid_final = 0.0;
  /// The largest d_ε over the last ultimate_window of the run: the practical-stability bound
  /// when sampling or noise keep d_ε from going to zero.
  double d_eps_ultimate = 0.0;
  double ultimate_window = 0.0;       ///< the window it was measured over [s]
  bool ideal_implementation = true;   ///< as in the options
  double observed_rate = 0.0;  ///< decay rate of d_ε [1/s] (TrackingEvaluationOptions::rate_fit_start); NaN if unfit
  // The lists keep their first TrackingEvaluationOptions::list_cap entries; the counts are exact.
  std::vector<double> reference_impacts;
  std::vector<double> plant_impacts;
  std::vector<ImpactPair> impact_pairs;  ///< one per reference impact
  long reference_impact_count = 0;  ///< all reference impacts (impact_pairs too has one each)
  long plant_impact_count = 0;      ///< all plant impacts
  /// Impacts left out as at the horizon (TrackingEvaluationOptions::horizon_tolerance).
  long reference_impacts_at_horizon = 0;
  long plant_impacts_at_horizon = 0;
  long missed_impacts = 0;  ///< reference impacts without a matched plant impact
  long extra_impacts = 0;   ///< plant impacts matched to no reference impact
  /// The last (up to) three matched pairs, in time order, wherever the list was cut.
  std::vector<ImpactPair> last_matched;
  /// max |mismatch| over the matched pairs [s]; NaN when none is matched.
  double max_matched_mismatch = 0.0;
  std::vector<StickingInterval> sticking;
  long sticking_count = 0;
  StickingInterval last_sticking;  ///< the last interval when sticking_count > 0
  /// Largest relative rise of V between consecutive samples of one flow interval,
  /// max (V_{k+1} − V_k)/V_k; negative when V decreased everywhere.
  double lyapunov_max_rise_flow = 0.0;
  /// Largest relative rise of V across a jump, max (V⁺ − V⁻)/V⁻.
  double lyapunov_max_rise_jump = 0.0;
  /// Sliding motions on switching surfaces (SwitchingRule::kFilippov).
  std::vector<SlidingInterval> sliding;
  long sliding_count = 0;
  double sliding_time = 0.0;  ///< total time on sliding motions, open ones up to the end [s]
  /// Largest relative rise of V between consecutive samples that both lie on one sliding motion
  /// (part of the flow rise too); NaN when no two such samples exist. Nothing in the paper
  /// covers sliding, so this is a finding either way.
  double lyapunov_max_rise_sliding = 0.0;
  bool converged = false;
  /// What the finite horizon shows, separating "slower" from "not attracted" (a map of
  /// `converged` alone reads a slow law as a small basin):
  ///  - "converged": the criterion above holds at the end;
  ///  - "converging": it does not yet, but the run reached its end off the constraint and d_ε
  ///    decays: at the fitted rate it at least halves over the fit window (rate · window ≥ ln 2)
  ///    and d_ε(end) < d_ε(0); time_to_converge says when the fitted rate would meet the
  ///    criterion;
  ///  - "stuck": the plant rests on the constraint at the end (d_ε cannot decay there);
  ///  - "not_converging": reached the end with d_ε not decaying;
  ///  - "ended_early": the run stopped before t_end (the status says why);
  ///  - "no_reference": the plant ran alone, there was nothing to track.
  std::string verdict = "not_converging";
  /// For "converging": t_end + ln(d_ε(end) / target) / rate, the time the fitted decay would
  /// meet the criterion [s]; NaN otherwise. An extrapolation, not a guarantee.
  double time_to_converge = std::numeric_limits<double>::quiet_NaN();
  long list_cap = 0;  ///< as in the options

  /// The plant rests on the constraint at the end of the run.
  bool StuckAtEnd() const { return sticking_count > 0 && last_sticking.open(); }
  /// One sentence saying what happened, e.g. that the plant came to rest at t = … ; and a
  /// second when the integrated reference's impacts drifted from the closed form's by more
  /// than kReferenceDriftLimit (SimulationResult::reference_impact_drift), which the errors then
  /// measure against as well.
  std::string Narrative(const SimulationResult& result) const;

  /// The drift of the integrated reference's impact times from the closed form's that the
  /// narrative reports [s]: a thousandth of a second, well above the drift of a run that tracks
  /// (the paper's example: 3e-8 s over 30 s) and below the mismatches it would hide.
  static constexpr double kReferenceDriftLimit = 1e-3;

 private:
  std::string TrackingNarrative(const SimulationResult& result) const;
};

/// Evaluates `result` with `yardstick`, so that every law is measured the same way: feeds
/// result.arc through a TrackingEvaluator (which a streamed run uses directly, with the same
/// outcome). @throws std::invalid_argument when `options` is not valid.
TrackingEvaluation EvaluateTracking(const SimulationResult& result, const TrackingYardstick& yardstick,
                                    const TrackingEvaluationOptions& options = {});

}  // namespace hytrack
