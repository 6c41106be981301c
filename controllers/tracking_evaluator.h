#pragma once

/// @file
/// The tracking evaluation computed row by row and event by event, as a run goes: what
/// EvaluateTracking() computes from a finished arc, in memory bounded by the options' list_cap
/// and the rows of the last ultimate_window, not by the horizon.

#include <deque>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/solver/arc_observer.h"

namespace hytrack {

/// The error measures of one row of the arc.
struct RowMeasures {
  double euclidean = 0.0;  ///< |x − r|
  double d_eps = 0.0;      ///< d_ε (5)
  double lyapunov = 0.0;   ///< Theorem 2's V
};

/// An ArcObserver that evaluates tracking as the rows and events come (give it to
/// Simulator::Simulate(), or forward to it from your own observer), then Finish(). Rows without
/// a reference (the plant alone) have no tracking error: their measures are NaN and only the
/// impacts, contact and sliding are evaluated.
///
/// Impact matching is the batch rule of EvaluateTracking() (each reference impact's nearest
/// plant impact, matched when nearer than half the interval to the neighbouring reference
/// impacts), decided as soon as it cannot change: a reference impact is settled when the next
/// one has come and, while its pair is still listed, when a plant impact after it has come. A
/// plant impact is matched to at most one reference impact (two windows around consecutive
/// reference impacts do not overlap), so extra impacts = plant impacts − matched pairs exactly.
class TrackingEvaluator : public ArcObserver {
 public:
  /// `t_end`: the requested horizon, where the decay-rate fit window is anchored.
  /// @throws std::invalid_argument when `options` is not valid.
  TrackingEvaluator(const TrackingYardstick& yardstick, const TrackingEvaluationOptions& options, double t0,
                    double t_end);

  void OnSample(const ArcSample& sample) override;
  void OnEvent(const HybridEvent& event) override;

  /// The measures of the last row given to OnSample().
  const RowMeasures& last() const;

  /// The evaluation of the run that produced the rows and events so far; `result` gives the
  /// status and the end time. Call once, after the run.
  TrackingEvaluation Finish(const SimulationResult& result);

 private:
  struct PendingReference {
    long index = 0;
    double t = 0.0;
    double before = 0.0;       // the last plant impact at or before t; NaN when none
    double after = 0.0;        // the first plant impact after t; NaN until one comes
    double window_prev = 0.0;  // 0.5 (t − previous reference impact); +inf for the first
    double window_next = 0.0;  // 0.5 (next reference impact − t); +inf until it comes
    bool next_known = false;
  };

  void AddReferenceImpact(double t);
  void AddPlantImpact(double t);
  // Whether a pending reference impact's pair can no longer change.
  bool Ready(const PendingReference& p) const;
  // Settles the pending reference impacts that can be; all of them when `finished`.
  void Settle(bool finished);
  void SettleOne(const PendingReference& p, bool single);
  template <typename T>
  void Keep(std::vector<T>* list, const T& value) const {
    if (static_cast<long>(list->size()) < options_.list_cap) list->push_back(value);
  }

  double SquaredDistance(const ArcSample& s) const;
  double Euclidean(const ExtendedState& s) const;

  const TrackingYardstick yardstick_;
  const TrackingEvaluationOptions options_;
  const double fit_from_;  // rows at or after it enter the decay-rate fit
  const double horizon_from_;  // impacts after it are at the horizon (not counted)
  TrackingEvaluation ev_;
  mutable RowMeasures last_;     // |x − r| (and a late row's d_ε) only when kept or asked for
  mutable bool euclidean_stale_ = false;
  mutable bool d_eps_stale_ = false;

  // Rows (their count is ev_.rows).
  // What the next row needs of the previous one.
  struct PreviousRow {
    double t = 0.0;
    int j_r = 0, j_x = 0;
    SampleKind kind = SampleKind::kGrid;
    bool sliding = false;
    ExtendedState state;
  };
  void Remember(const ArcSample& s);
  PreviousRow previous_;
  bool previous_has_reference_ = false;
  double previous_v_ = 0.0;
  double floor_ = 0.0;  // options.lyapunov_floor · V(t0)
  // The rate fit over [fit_from_, fit_to_]: (t, d_ε²) of the rows at the jumps, every
  // fit_stride_-th of them (at most 2 kFitRows); and per bin of the grid rows the one with the
  // largest d_ε² ((0, 0): none yet).
  static constexpr std::size_t kFitRows = 64;
  const double fit_to_;
  std::vector<std::pair<double, double>> fit_rows_;
  long fit_seen_ = 0, fit_stride_ = 1;
  std::vector<std::pair<double, double>> fit_grid_bins_;
  // d_ε over the trailing ultimate_window: a decreasing deque of (t, d_ε), front the max, for
  // the rows before t_end − ultimate_window. The rows after it (late_from_), which are in the
  // final window whenever the run reaches t_end, are kept as they come, without comparisons,
  // and Finish takes the max over both of the rows in the final window.
  std::deque<std::pair<double, double>> window_max_;
  const double late_from_;
  // A late row keeps d_ε²: with `deferred_` (no series kept, always_fit_rate false) its root is
  // taken only when asked (last(), LateMax).
  struct LateRow {
    double t = 0.0;
    double squared = 0.0;
    bool grid = false;
  };
  const bool deferred_;
  std::vector<LateRow> late_rows_;
  void AddToFit(double t, double squared, bool grid);
  double FitRate() const;
  double LateMax(double from) const;

  // Impacts.
  std::deque<PendingReference> pending_;
  double last_reference_ = 0.0;  // valid when reference_impact_count > 0
  double last_plant_ = 0.0;      // valid when plant_impact_count > 0
  long matched_ = 0;

  // Sliding: the open motion's start.
  bool sliding_open_ = false;
  double last_sliding_start_ = 0.0;
};

}  // namespace hytrack
