#pragma once

/// @file
/// Where a hybrid run's rows and events go: into SimulationResult::arc or to an ArcObserver, and
/// the output grid t0 + k·output_dt sampled from the segment integrator's dense output.

#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/hybrid_arc.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

class ArcRecorder {
 public:
  /// Rows and events go to `observer` when it is not null, else into `arc`. Both must outlive
  /// the recorder, and so must `model`, whose phase gives each row's mode.
  ArcRecorder(const HybridProblem& problem, const SimulatorOptions& options,
              const ClosedLoopModel& model, ArcObserver* observer, HybridArc* arc);

  /// A row at hybrid time (t, j_r, j_x) in the model's current phase: its mode (the blend's
  /// dominant mode under SwitchingRule::kSmooth), its sliding mode, and, with
  /// SimulatorOptions::record_inputs, u and the contact force λ of (2) (NaN when the model fails
  /// there; the run's status says why).
  void Record(double t, int j_r, int j_x, const State& r, const State& x, SampleKind kind);
  /// An entry of the event log.
  void Log(const HybridEvent& event);
  /// The grid rows at t0 + k·output_dt ≤ t (and ≤ t_end) not yet recorded, from `integrator`'s
  /// dense output over its last step, or at (r, x) when `integrator` is null. Nothing when
  /// output_dt = 0. Throws std::runtime_error when the dense output fails.
  void GridUpTo(double t, int j_r, int j_x, const State& r, const State& x,
                const SegmentIntegrator* integrator);
  /// The grid records the state at t (output_dt > 0 and t ≥ output_from): no start row needed.
  bool GridCovers(double t) const;
  /// The last row recorded lies at t.
  bool LastRowAt(double t) const { return recorded_ && last_recorded_ == t; }

 private:
  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  const ClosedLoopModel& model_;
  ArcObserver* const observer_;
  HybridArc* const arc_;
  long next_grid_ = 0;
  bool recorded_ = false;       // a row has been recorded ...
  double last_recorded_ = 0.0;  // ... at this time
};

}  // namespace hytrack
