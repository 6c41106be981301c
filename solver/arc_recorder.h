#pragma once

/// @file
/// (internal) Where a hybrid run's rows and events go: into SimulationResult::arc or to an
/// ArcObserver, and the output grid t0 + k·output_dt sampled from the segment integrator's
/// dense output. A row given to an observer is the recorder's own, whose vectors keep their
/// storage from row to row: a streamed run allocates nothing per row.

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <vector>

#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/hybrid_arc.h"
#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulation_result.h"

namespace hytrack {

template <int N>
class ArcRecorder {
 public:
  using Model = ClosedLoopModel<N>;
  using Copies = typename Model::Copies;

  /// Rows and events go to `observer` when it is not null, else into `result`'s arc; the
  /// contact drift goes into `result`. `model`, whose phase gives each row's mode, and both
  /// must outlive the recorder.
  ArcRecorder(const HybridProblem& problem, const SimulatorOptions& options, Model& model, ArcObserver* observer,
              SimulationResult* result)
      : problem_(problem), options_(options), model_(model), observer_(observer), result_(result) {
    if (options_.output_dt > 0.0 && options_.output_from > problem_.t0) {
      next_grid_ = static_cast<long>(std::ceil((options_.output_from - problem_.t0) / options_.output_dt));
    }
    dense_.resize(static_cast<std::size_t>(model.Size()));
    row_ = ArcSample(model.n(), model.num_inputs(), model.has_reference());
    if (observer_ == nullptr) {
      // Room for the grid and a few dozen events' rows, so that the arc rarely grows by moving;
      // at most 65 536 rows (16 MB) up front, for a long run that may end early.
      double rows = 64.0;
      if (options_.output_dt > 0.0) rows += (problem_.t_end - problem_.t0) / options_.output_dt;
      result_->arc.samples.reserve(static_cast<std::size_t>(std::min(rows, 65536.0)));
      result_->arc.events.reserve(64);
    }
    event_ = HybridEvent(model.n(), model.has_reference());
  }

  /// A row at hybrid time (t, j_r, j_x) of the copies c in the model's current phase: its mode
  /// (the blend's dominant mode under SwitchingRule::kSmooth), its sliding mode, and, with
  /// SimulatorOptions::record_inputs, u and the contact force λ (NaN when the model fails
  /// there; the run's status says why).
  void Record(double t, int j_r, int j_x, Copies* c, SampleKind kind) {
    const SegmentPhase<N>& phase = model_.phase();
    // Filled in place: the recorder's own row for an observer, else a new row of the arc.
    ArcSample& s = observer_ != nullptr
                       ? row_
                       : result_->arc.samples.emplace_back(model_.n(), model_.num_inputs(), model_.has_reference());
    s.t = t;
    s.j_r = j_r;
    s.j_x = j_x;
    if (model_.has_reference()) {
      s.r_q = c->r_q;
      s.r_v = c->r_v;
    }
    s.q = c->q;
    s.v = c->v;
    s.mode = phase.mode;
    s.sliding_mode = phase.sliding.active() ? phase.sliding.mode_negative : -1;
    s.contact = phase.contact;
    s.lambda = 0.0;
    s.kind = kind;
    try {
      s.gap = model_.Gap(c->q);
      if (model_.smooth() && model_.NumSwitching() > 0) {
        const std::vector<double>& sw = model_.SwitchingFunctionsAt(t, c);
        signs_.resize(sw.size());
        for (std::size_t i = 0; i < sw.size(); ++i) signs_[i] = sw[i] >= 0.0 ? 1 : -1;
        s.mode = model_.law()->ModeFromSigns(signs_.data());
      }
      if (options_.record_inputs) {
        s.lambda = model_.ContactForce(t, c, &u_);
        s.u = u_;
      }
      if (phase.contact) {
        result_->contact_gap_drift = std::max(result_->contact_gap_drift, std::fabs(s.gap));
        result_->contact_velocity_drift =
            std::max(result_->contact_velocity_drift, std::fabs(model_.NormalVelocity(c->q, c->v)));
      }
    } catch (const std::exception&) {
      s.u.setConstant(std::numeric_limits<double>::quiet_NaN());
      s.lambda = std::numeric_limits<double>::quiet_NaN();
    }
    recorded_ = true;
    last_recorded_ = t;
    if (observer_ != nullptr) observer_->OnSample(s);
  }

  /// An entry of the event log.
  void Log(const HybridEvent& event) {
    if (observer_ != nullptr) {
      observer_->OnEvent(event);
    } else {
      result_->arc.events.push_back(event);
    }
  }

  /// The next entry of the event log, to be filled in place and then passed to Commit(): the
  /// recorder's own (whose vectors keep their storage) with an observer, else a new entry of the
  /// arc. Either way nothing is copied.
  HybridEvent& NewEvent() {
    return observer_ != nullptr ? event_ : result_->arc.events.emplace_back(model_.n(), model_.has_reference());
  }
  /// Hands the entry NewEvent() gave to the observer (nothing to do for the arc).
  void Commit() {
    if (observer_ != nullptr) observer_->OnEvent(event_);
  }

  /// The grid rows at t0 + k·output_dt ≤ t (and ≤ t_end) not yet recorded, from `integrator`'s
  /// dense output over its last step, or at c when `integrator` is null. Nothing when
  /// output_dt = 0. Throws std::runtime_error when the dense output fails.
  void GridUpTo(double t, int j_r, int j_x, Copies* c, const SegmentIntegrator* integrator) {
    if (options_.output_dt <= 0.0) return;
    const double end = problem_.t_end + Coincidence(problem_.t_end);
    for (;;) {
      const double tg = problem_.t0 + static_cast<double>(next_grid_) * options_.output_dt;
      if (tg > t || tg > end) return;
      if (integrator != nullptr) {
        if (!integrator->Dense(tg, dense_.data())) {
          throw std::runtime_error("dense output failed at the grid time " + FormatShortest(tg));
        }
        model_.Unpack(tg, dense_.data(), &grid_);
        Record(tg, j_r, j_x, &grid_, SampleKind::kGrid);
      } else {
        Record(tg, j_r, j_x, c, SampleKind::kGrid);
      }
      ++next_grid_;
    }
  }
  /// The grid records the state at t (output_dt > 0 and t ≥ output_from): no start row needed.
  bool GridCovers(double t) const { return options_.output_dt > 0.0 && options_.output_from <= t; }
  /// The last row recorded lies at t.
  bool LastRowAt(double t) const { return recorded_ && last_recorded_ == t; }

 private:
  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  Model& model_;
  ArcObserver* const observer_;
  SimulationResult* const result_;
  long next_grid_ = 0;
  bool recorded_ = false;       // a row has been recorded ...
  double last_recorded_ = 0.0;  // ... at this time
  ArcSample row_;
  HybridEvent event_;  // the entry handed to an observer, reused
  std::vector<double> dense_;
  std::vector<int> signs_;
  Copies grid_;
  typename Model::Input u_;
};

}  // namespace hytrack
