#include "hytrack/controllers/tracking_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

bool TrackingEvaluationOptions::IsValid(std::string* error) const {
  const char* kStruct = "TrackingEvaluationOptions";
  return CheckPositive(kStruct, "converged_ratio", converged_ratio, error) &&
         CheckNonNegative(kStruct, "rate_fit_start", rate_fit_start, error) &&
         (rate_fit_start < 1.0 ||
          Violation(kStruct, "rate_fit_start", FormatShortest(rate_fit_start),
                    "0 <= rate_fit_start < 1", error)) &&
         CheckNonNegative(kStruct, "lyapunov_floor", lyapunov_floor, error) &&
         (rate_fit_bins >= 3 ||
          Violation(kStruct, "rate_fit_bins", std::to_string(rate_fit_bins), "rate_fit_bins >= 3", error)) &&
         CheckNonNegative(kStruct, "ultimate_window", ultimate_window, error) &&
         CheckNonNegative(kStruct, "horizon_tolerance", horizon_tolerance, error) &&
         (list_cap >= 1 ||
          Violation(kStruct, "list_cap", std::to_string(list_cap), "list_cap >= 1", error));
}

TrackingYardstick TrackingYardstick::For(std::shared_ptr<const MechanicalModel> model, const Eigen::VectorXd& q_star,
                                         const Eigen::MatrixXd& P) {
  TrackingYardstick y;
  const int n = model->num_dofs();
  const double eps = model->restitution();
  y.distance = std::make_shared<TrackingErrorMeasure>(model, q_star, eps);
  y.lyapunov = std::make_shared<DissipativeTrackingLaw>(Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n), P,
                                                        eps, ImpactLinearization::At(*model, q_star), "yardstick");
  return y;
}

TrackingEvaluation EvaluateTracking(const SimulationResult& result, const TrackingYardstick& yardstick,
                                    const TrackingEvaluationOptions& options) {
  const std::vector<ArcSample>& samples = result.arc.samples;
  const double t0 = samples.empty() ? 0.0 : samples.front().t;
  // A result assembled by hand may not say its horizon: then the run's own end.
  const double t_end = result.requested_end > t0 ? result.requested_end
                                                 : (samples.empty() ? t0 : samples.back().t);
  TrackingEvaluator evaluator(yardstick, options, t0, t_end);
  for (const ArcSample& s : samples) evaluator.OnSample(s);
  for (const HybridEvent& e : result.arc.events) evaluator.OnEvent(e);
  return evaluator.Finish(result);
}

std::string TrackingEvaluation::Narrative(const SimulationResult& result) const {
  std::string story = TrackingNarrative(result);
  if (result.reference_impact_drift > kReferenceDriftLimit) {
    std::ostringstream s;
    s.precision(3);
    s << " The integrated reference's impacts drifted up to " << result.reference_impact_drift
      << " s from the closed form's (more than " << kReferenceDriftLimit
      << " s), and the errors are measured against it: --reference analytic (reference.source: analytic) tracks "
         "the closed form.";
    story += s.str();
  }
  return story;
}

std::string TrackingEvaluation::TrackingNarrative(const SimulationResult& result) const {
  std::ostringstream s;
  s.precision(3);
  if (result.status == SimulationStatus::kInterrupted) {
    s << "the run was interrupted at t = " << result.end_time << " of " << result.requested_end
      << " s. ";
  } else if (!result.ReachedEnd()) {
    s << "the run stopped early (" << ToString(result.status) << " at t = " << result.end_time
      << "): " << result.message << ". ";
  }
  if (verdict == "no_reference") {
    s << "the plant ran alone (no reference): " << plant_impact_count << " impacts";
    if (sticking_count > 0) {
      s << ", persistent contact " << sticking_count << (sticking_count == 1 ? " time" : " times")
        << " from t = " << sticking.front().start;
      s << (StuckAtEnd() ? ", resting on the constraint at the end" : "");
    }
    s << ".";
    return s.str();
  }
  if (StuckAtEnd()) {
    s << "the plant's impacts accumulated and it came to rest on the constraint at t = "
      << last_sticking.start << " and never lifted off; d_eps stays near " << d_eps_final
      << ".";
    return s.str();
  }
  if (sticking_count > 0) {
    s << "the plant stuck to the constraint " << sticking_count << (sticking_count == 1 ? " time" : " times")
      << " and lifted off; ";
  }
  if (sliding_count > 0) {
    s << "it slid on a switching surface " << sliding_count << (sliding_count == 1 ? " time" : " times") << " for "
      << sliding_time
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
    const double last = last_matched.empty() ? kNaN : last_matched.back().mismatch;
    if (std::isfinite(last)) s << "; the last impact-time mismatch is " << last << " s";
    s << ".";
  } else {
    // A run that stopped early is not judged: it did not reach its horizon.
    s << (result.ReachedEnd() ? "no convergence: d_eps went from " : "up to there d_eps went from ")
      << d_eps_initial << " to " << d_eps_final << " with " << missed_impacts << " missed and "
      << extra_impacts << " extra plant impacts.";
  }
  return s.str();
}

}  // namespace hytrack
