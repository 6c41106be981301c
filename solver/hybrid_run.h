#pragma once

/// @file
/// (internal) One run of Simulator: the hybrid loop over segments of the closed loop (7), and
/// what ends a segment and what happens then, for a model of N degrees of freedom (N = 1 known
/// at compile time, or Eigen::Dynamic). Its pieces have files of their own: ClosedLoopModel
/// (the flow in a segment's frozen mode and phase), SegmentEventSet (the root functions), the
/// integrators (CvodeIntegrator, AffineFlowIntegrator), contact_phase.h (Zeno), sliding_motion.h
/// (Filippov), SampledInput (the zero-order hold) and ArcRecorder (rows, events, the output
/// grid). The loop's definitions are in hybrid_run_loop-inl.h (the loop and its segments),
/// hybrid_run_events-inl.h (roots, stops, impacts, contact, sliding) and
/// hybrid_run_sampling-inl.h (the sampled law and the recording), hybrid_run_segment-inl.h (a
/// segment's integrators, stops, key, mode and pieces); hybrid_run_one_dof.cc and
/// hybrid_run_dynamic.cc instantiate it.

#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/arc_observer.h"
#include "hytrack/solver/arc_recorder.h"
#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/reference_flow.h"
#include "hytrack/solver/reference_time_basis.h"
#include "hytrack/solver/sampled_input.h"
#include "hytrack/solver/segment_event_set.h"
#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulation_result.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

// The loop (Run) steps the segment's integrator. Each return is one of
//  - a step: record the grid up to it and go on;
//  - a root (HandleRoots): an impact of either copy (ApplyImpacts), a lift-off, a switching
//    root (a mode switch, or the start of a sliding motion: EnterSliding), the end of a sliding
//    motion, or an extremum of a root function, where a root a step-end check missed is looked
//    for (SegmentEventSet::CertifyExtremum);
//  - a stop time (HandleStop): a breakpoint of the model, the reference or the law, a
//    closed-form reference impact (and under affine the end of its time basis's flight), a
//    sample or a delayed update of a sampled law, a detection of reference spreading, t_end;
// and every event but a plain extremum starts a new segment (BeginSegment), in which the mode,
// the pieces and the phase (free, in contact, sliding) are frozen.
template <int N>
class HybridRun {
 public:
  HybridRun(const HybridProblem& problem, const SimulatorOptions& options, ArcObserver* observer);
  HybridRun(const HybridRun&) = delete;
  HybridRun& operator=(const HybridRun&) = delete;

  SimulationResult Run();

 private:
  using Model = ClosedLoopModel<N>;
  using Copies = typename Model::Copies;
  using Vec = typename Model::Vec;
  using Input = typename Model::Input;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // SegmentSystem callbacks: the closed loop (7) and the segment's event set.
  static int RightHandSide(double t, const double* y, double* ydot, void* data);
  static int RootFunctions(double t, const double* y, double* g, void* data);
  // While sliding (method affine): the two sides' fields and the surface (SegmentSystem).
  static int SideRightHandSide(double t, const double* y, int side, double* ydot, void* data);
  static int SurfaceFunction(double t, const double* y, double* s, void* data);

  // The loop (hybrid_run_loop-inl.h).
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
  int SelectMode(double t, Copies* c, double segment_end, std::vector<int>* signs);
  void UpdateWatched();
  double NextStopTime() const;
  double StopWindow() const;  // SegmentIntegrator::SetStopWindow for the current segment
  void TakeStopBeforeRoot();   // a root past the stop, within the window
  const std::vector<double>& SegmentKey();  // SegmentIntegrator::SetSegmentKey, the same
  void FollowExactReference();  // the reference's exact flow on a sliding segment (affine)
  void Unpack();  // c_ from y_ at t_
  void SetBasis();  // the time basis in y_ at t_ on its flight

  // Events: what ends a segment, and what happens then (hybrid_run_events-inl.h).
  void HandleRoots(double t);
  void HandleSwitchingRoots();
  void HandleStop(double t);
  void ProcessStopAt(double t);
  void ApplyImpacts(bool reference, bool plant);
  bool OnConstraint(const Vec& q) const;
  void EnterContact(double start_time, bool accumulated);
  void LiftOff();
  void EnterSliding(int i, int mode_positive, int mode_negative, const SurfaceRates& rates);
  void EndSliding(const char* reason, const SurfaceRates& rates);
  bool CountSwitch();
  void CheckEventLimit();

  // The sampled-data implementation, samples and updates are stop times; recording
  // (hybrid_run_sampling-inl.h).
  void ServeSampleAt(double t);
  void TakeSample();
  void ApplyUpdate();
  void TrackRequestedInput(double t);  // continuous law: |u| asked for, at integrator returns
  void Record(double t, SampleKind kind);
  void SampleGridUpTo(double t);
  void LogEvent(EventKind kind, EventCopy copy, const Copies& pre, int mode_before, double value,
                const SlidingInfo* sliding = nullptr);
  void Fail(SimulationStatus status, const std::string& message);
  std::string DescribeNow() const { return model_.Describe(t_, c_); }

  const HybridProblem& problem_;
  const SimulatorOptions& options_;
  ArcObserver* const observer_;  // KeepGoing after every step; it also gets the rows (recorder_)
  const TrackingLaw* law_;        // null: u = 0
  const Reference* reference_;    // null: the plant alone
  const bool integrated_;
  const bool closed_form_;       // the reference comes from its closed form (stops at its impacts)
  const int num_switching_;
  const bool uses_history_;  // the law's mode follows the impact history (reference spreading)
  const double restitution_;
  std::unique_ptr<const ReferenceTimeBasis> basis_;  // affine only, when the reference needs it
  Model model_;
  SegmentPhase<N>& phase_;  // the model's: mode, contact, sliding, pieces, signs, watched
  SegmentEventSet<N> event_set_;
  SampledInput input_;
  SimulationResult result_;
  ArcRecorder<N> recorder_;
  bool has_rates_ = false;  // the law gives SwitchingRates

  SegmentSystem system_;
  std::unique_ptr<SegmentIntegrator> flow_integrator_;     // the method's integrator
  // Method affine while sliding: the sliding field's series (an affine integrator over
  // sliding_system_), and CVODE Adams for a segment whose field it cannot build.
  SegmentSystem sliding_system_;
  std::unique_ptr<SegmentIntegrator> sliding_series_;
  std::unique_ptr<SegmentIntegrator> sliding_integrator_;
  SegmentIntegrator* integrator_ = nullptr;  // the current segment's
  std::vector<double> y_;  // the integrator's state

  // Hybrid state at the current event time; inside a segment the continuous state is in y_.
  double t_ = 0.0;
  Copies c_, pre_, side_;
  std::vector<double> segment_key_;
  // Scratch signs of BeginSegment and of the events that call it (one each: they nest).
  std::vector<int> segment_signs_, exit_signs_, switch_signs_, plus_signs_, minus_signs_, sliding_signs_, stop_signs_,
      impact_signs_, sample_signs_;
  std::vector<double> ahead_, f_old_, f_new_;
  bool stop_in_root_ = false;  // HandleRoots took a breakpoint in the window (TakeStopBeforeRoot)
  ReferenceFlow reference_flow_;  // FollowExactReference
  double last_return_ = 0.0;  // the integrator's previous return in this segment
  int j_r_ = 0;
  int j_x_ = 0;
  long flight_offset_ = 0;  // the closed form's flight at t0
  long basis_flight_ = 0;   // the flight the time basis describes
  double last_lift_off_ = -std::numeric_limits<double>::infinity();
  double stop_time_ = kInf;  // the current segment's stop time; +inf when none is pending
  std::vector<int> roots_found_;

  long segments_ = 0;
  long steps_ = 0;
  long event_count_ = 0;
  std::deque<double> switch_times_;  // the last chattering_switches + 1 switch times
  bool done_ = false;
};

}  // namespace hytrack
