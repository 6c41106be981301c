#pragma once

/// @file
/// One run of HybridSimulator (internal): the hybrid loop over segments of the closed loop (7),
/// and what ends a segment and what happens then. Its pieces have files of their own:
/// ClosedLoopModel (the flow in a segment's frozen mode and phase), SegmentEventSet (the root
/// functions), the integrators (CvodeIntegrator, AffineFlowIntegrator), contact_phase.h (Zeno,
/// sticking, lift-off), sliding_motion.h (Filippov), SampledInput (the zero-order hold) and
/// ArcRecorder (rows, events, the output grid).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/arc_recorder.h"
#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/sampled_input.h"
#include "hytrack/solver/segment_event_set.h"
#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulation_result.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

// The loop (Run) steps the segment's integrator. Each return is one of
//  - a step: record the grid up to it and go on;
//  - a root (HandleRoots): an impact (ApplyImpacts), a lift-off, a switching root (a mode
//    switch, or the start of a sliding motion: EnterSliding), the end of a sliding motion, or an
//    extremum of a root function, where a root a step-end check missed is looked for
//    (SegmentEventSet::CertifyExtremum);
//  - a stop time (HandleStop): a breakpoint, a closed-form reference impact, a sample or a
//    delayed update of a sampled law, t_end;
// and every event but a plain extremum starts a new segment (BeginSegment), in which the mode,
// the pieces and the phase (free, stuck, sliding) are frozen.
class SimulationRun {
 public:
  SimulationRun(const HybridProblem& problem, const SimulatorOptions& options,
                ArcObserver* observer);

  SimulationResult Run();

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // SegmentSystem callbacks: the closed loop (7) and the segment's event set.
  static int RightHandSide(double t, const double* y, double* ydot, void* data);
  static int RootFunctions(double t, const double* y, double* g, void* data);
  // While sliding (method affine): the two sides' fields and the surface (SegmentSystem).
  static int SideRightHandSide(double t, const double* y, int side, double* ydot, void* data);
  static int SurfaceFunction(double t, const double* y, double* s, void* data);

  // The loop (simulation_run.cc).
  void Initialize();
  void Start();
  void Step();
  void StepFailed(int flag);
  void Finish();

  // Segments.
  void CreateIntegrators();
  SegmentIntegrator* SlidingIntegrator();
  SegmentIntegrator* CvodeSlidingIntegrator();
  void RestartIntegrator(SegmentIntegrator* integrator);
  void BeginSegment(const std::vector<int>* forced_signs = nullptr);
  void FreezePieces();
  int SelectMode(double t, const State& r, const State& x, double segment_end,
                 std::vector<int>* signs) const;
  void UpdateWatched();
  double NextStopTime() const;
  double StopWindow() const;  // SegmentIntegrator::SetStopWindow for the current segment
  void TakeStopBeforeRoot();   // a root past the stop, within the window
  const std::vector<double>& SegmentKey();  // SegmentIntegrator::SetSegmentKey, the same
  void FollowExactReference();  // the reference's exact flow on a sliding segment (affine)

  // Events: what ends a segment, and what happens then (simulation_run_events.cc).
  void HandleRoots(double t);
  void HandleSwitchingRoots();
  void HandleStop(double t);
  void ProcessStopAt(double t);
  void ApplyImpacts(bool reference, bool plant);
  void EnterSticking(double start_time);
  void EnterSliding(int i, int mode_positive, int mode_negative, const SurfaceRates& rates);
  void EndSliding(const char* reason, const SurfaceRates& rates);
  bool CountSwitch();
  void CheckEventLimit();
  // The sampled-data implementation (ImplementationOptions): samples and updates are stop times.
  void ServeSampleAt(double t);
  void TakeSample();
  void ApplyUpdate();
  void TrackRequestedInput(double t);  // continuous law: |u| asked for, at integrator returns

  // Recording (ArcRecorder) at the current hybrid time.
  void Record(double t, const State& r, const State& x, SampleKind kind);
  void SampleGridUpTo(double t);
  void LogEvent(EventKind kind, EventCopy copy, const State& r_pre, const State& x_pre,
                int mode_before, double value, const SlidingInfo* sliding = nullptr);
  void Fail(SimulationStatus status, const std::string& message);

  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  ArcObserver* const observer_;  // KeepGoing after every step; it also gets the rows (recorder_)
  const Plant& plant_;
  const Force& force_;
  const Force* feedforward_;
  const TrackingController& controller_;
  const ReferenceTrajectory* closed_form_;
  const bool integrated_;
  const int num_switching_;
  const bool uses_history_;  // the law's mode follows the impact history (reference spreading)
  ClosedLoopModel model_;
  SegmentPhase& phase_;  // the model's: mode, stuck, sliding, pieces, signs, watched
  SegmentEventSet event_set_;
  const ImplementationOptions& implementation_;
  SampledInput input_;
  SimulationResult result_;
  ArcRecorder recorder_;
  bool has_rates_ = false;  // the law gives SwitchingRates

  SegmentSystem system_;
  std::unique_ptr<SegmentIntegrator> flow_integrator_;     // the method's integrator
  // Method affine while sliding: the sliding field's series (AffineFlowIntegrator over
  // sliding_system_), and CVODE Adams for a segment whose field it cannot build.
  SegmentSystem sliding_system_;
  std::unique_ptr<AffineFlowIntegrator> sliding_series_;
  std::unique_ptr<SegmentIntegrator> sliding_integrator_;
  SegmentIntegrator* integrator_ = nullptr;                // the current segment's
  double y_[4] = {0.0, 0.0, 0.0, 0.0};  // the integrator's state: (r, x) or x

  // Hybrid state at the current event time; inside a segment the continuous state is in y_.
  double t_ = 0.0;
  std::vector<double> segment_key_;
  // Scratch signs of BeginSegment and of the events that call it (one each: they nest).
  std::vector<int> segment_signs_, exit_signs_, switch_signs_, plus_signs_, minus_signs_,
      sliding_signs_, impact_signs_;
  bool stop_in_root_ = false;  // HandleRoots took a breakpoint in the window (TakeStopBeforeRoot)
  ReferenceFlow reference_flow_;  // FollowExactReference
  double last_return_ = 0.0;  // the integrator's previous return in this segment
  State r_ = State::Zero();
  State x_ = State::Zero();
  int j_r_ = 0;
  int j_x_ = 0;
  int reference_interval_offset_ = 0;  // closed-form interval index at t0
  double stop_time_ = kInf;  // the current segment's stop time; +inf when none is pending
  std::vector<int> roots_found_;

  long segments_ = 0;
  long steps_ = 0;
  long event_count_ = 0;
  double chatter_window_start_ = -kInf;
  int chatter_count_ = 0;
  bool done_ = false;
};

}  // namespace hytrack
