#pragma once

/// @file
/// One run of MechanicalSimulator (internal): the hybrid loop of the n-DOF extended system (a
/// reference copy r and a plant copy x of M(q) v̇ + h = B u + Wᵀλ, issue 21) over segments, and
/// what ends a segment and what happens then. Its pieces are in files of their own:
/// - mechanical_run.cc: the loop (Begin, IntegrateSegment, HandleStop, Finish);
/// - mechanical_run_flow.cc: the state's layout, the reference, the flow with the contact
///   force, the right-hand side and root functions the integrators call;
/// - mechanical_run_modes.cc: a switched law's modes, Filippov sliding on its surfaces and the
///   search for a switching surface crossed and left within one step;
/// - mechanical_run_events.cc: impacts, persistent contact and lift-off, the sampled-data hold
///   and the recording (rows, events, Theorem 2's V along the run), and the search for a gap
///   that dipped below zero within one step;
/// - ReferenceTimeBasis: the generated reference's flights under method affine.

#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hytrack/controllers/mechanical_tracking_law.h"
#include "hytrack/models/frozen_piece_model.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/solver/mechanical_observer.h"
#include "hytrack/solver/mechanical_problem.h"
#include "hytrack/solver/reference_time_basis.h"
#include "hytrack/solver/sampled_input.h"
#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

// The loop steps the segment's integrator up to the next stop: t_end, a sample or a delayed
// update, the closed-form reference's next impact (and, under affine, its flight's end), the
// reference's or the model's next breakpoint (their pieces are fixed per segment), a reference-spreading law's
// next detection or window end. A return is
//  - a step: record the output grid up to it and go on;
//  - a root: an impact of either copy, a lift-off (λ falls to zero), a switching surface
//    crossed or a sliding motion's exit (a minimum of a gap or of σ s below zero is first
//    located where it crossed);
//  - the stop time.
// HandleStop then applies, in this order: the rows before the stop, the reference's piece
// from the stop on, the reference's impact, the plant's impact or
// lift-off (and accumulation into contact), the law's new mode or sliding motion, the sample
// or update due, and the impact history's mode.
class MechanicalRun {
 public:
  using VectorXd = Eigen::VectorXd;

  // `problem` and `options` are valid (MechanicalSimulator checks them) and outlive the run.
  MechanicalRun(const MechanicalProblem& problem, const SimulatorOptions& options, MechanicalResult* out,
                MechanicalObserver* observer);
  MechanicalRun(const MechanicalRun&) = delete;
  MechanicalRun& operator=(const MechanicalRun&) = delete;

  // Runs from t0 until t_end or the first failure; *out holds the status, the message, the
  // rows (without an observer), the events and the statistics.
  void Execute();

 private:
  // The loop's pieces (mechanical_run.cc); false once the run has ended (Finish was called).
  bool Begin();
  void MakeIntegrators();
  double StopTime() const;
  bool IntegrateSegment(int* found);
  bool HandleStop(const int* found);
  void Finish(SimulationStatus status, std::string message);

  // The layout of y = (r_q, r_v, x_q, x_v) with the integrated reference, (x_q, x_v) with its
  // closed form, and under method affine, when the reference needs it, the time basis z after them.
  int size() const { return (integrated_ ? 4 : 2) * n_ + (basis_ ? ReferenceTimeBasis::kSize : 0); }
  int plant_offset() const { return integrated_ ? 2 * n_ : 0; }
  int basis_offset() const { return (integrated_ ? 4 : 2) * n_; }
  VectorXd Plant(const double* y, int part) const { return Eigen::Map<const VectorXd>(y + plant_offset() + part, n_); }
  const MechanicalImplementation& implementation() const { return p_.implementation; }

  // The basis at time t on the current flight (affine; set at every restart).
  void SetBasis(double t, double* y) const {
    if (basis_) basis_->Set(t, flight_, y + basis_offset());
  }
  // The reference's piece from t on (to its next breakpoint): at a stop, after the rows before it.
  // The model's piece likewise (a force with breakpoints, MechanicalModel::Piece).
  void FreezePiece(double t) {
    piece_ = p_.reference->Piece(t, p_.reference->NextBreakpoint(t));
    model_.set_piece(p_.model->Piece(t, p_.model->NextBreakpoint(t)));
  }
  // The end of the flight the basis describes: a stop of the integrated reference under affine
  // (the closed form's flights end at its impacts, which are stops anyway).
  double FlightEnd() const { return p_.reference->ImpactTime(flight_); }

  // The reference at (t, y): (q, v) and its acceleration.
  struct ReferenceAt {
    VectorXd q, v, a;
  };
  void Reference(double t, const double* y, VectorXd* q, VectorXd* v, VectorXd* a) const;

  // u_ff of the closed form, at t or (affine) from the time basis in y: M q̈ + h of the flight.
  VectorXd Feedforward(double t, const double* y) const;

  // The plant's acceleration at (t, y), with the law's input `u` and, in contact, the
  // stabilised contact force λ = −(W M⁻¹(B u − h) + Ẇ v + 2αγ + α² g_N) / (W M⁻¹Wᵀ). M(x) and
  // h(t, x) are computed once and shared with the law (PlantTerms).
  // `reference`, when given, is Reference(t, y), computed by the caller (the right-hand side
  // and the root functions need it too).
  VectorXd Flow(double t, const double* y, VectorXd* u_out, double* lambda,
                const ReferenceAt* reference = nullptr) const;

  // The plant's state as the law sees it: y's, and in contact the state on the constraint (the
  // stabilisation's drift removed along M⁻¹Wᵀ: g_N and W v to first order, exactly for a linear
  // constraint; for n = 1 exactly (0, 0) as in 1 DOF). A law's switching functions can vanish
  // identically there (law (12)'s V_c − V_a at x = 0), and the drift's sign must not decide them.
  // Under the exact flow the restarts in contact also put y itself there.
  void LawState(const double* y, VectorXd* q, VectorXd* v) const;

  // M(q) and h(t, q, v) of the plant at (q, v), for the flow and the law.
  PlantTerms Terms(double t, VectorXd q, VectorXd v) const;

  // What the law asks for at time t with the reference of y (or `reference`, Reference(t, y))
  // and the plant (measured) in `x`.
  VectorXd LawInput(double t, const double* y, const PlantTerms& x, int mode,
                    const ReferenceAt* reference = nullptr) const;

  // |u_i| ≤ u_max_i.
  VectorXd Saturate(VectorXd u) const;

  // The normal acceleration γ̇ = W v̇ + Ẇ v of the plant's free flow at (t, y).
  double NormalAcceleration(double t, const double* y) const;

  // λ̇ in contact, by a central difference along the flow (λ depends on t through the law too).
  double ContactForceRate(double t, const double* y) const;

  static int Rhs(double t, const double* y, double* ydot, void* data);

  // g_0: the reference's gap (integrated only); g_1: the plant's gap, or λ in contact. Under
  // CVODE also their rates (g_2 the plant's normal velocity, or λ̇ in contact; g_3 the integrated
  // reference's normal velocity), watched rising through 0: a minimum of a gap or of λ, where a
  // dip below zero shorter than a step is found (the step-end sign check of g_0, g_1 cannot see
  // it). The exact integrator decides the signs itself: there they are constant.
  static int Roots(double t, const double* y, double* g, void* data);

  // ṡ_i along the fields of modes m₊ and m₋ at (t, y) (the free flow, the saturated inputs),
  // and the inputs; false when the law gives no rates.
  bool RatesAcross(double t, const double* y, const PlantTerms& x, int i, int mode_positive, int mode_negative,
                   SurfaceRates* rates, VectorXd* u_positive, VectorXd* u_negative) const;

  // Filippov's input on the surface of sliding_ (Utkin's equivalent control), α stabilised
  // against drift (SlidingWeight); α is returned through `alpha`.
  VectorXd SlidingInput(double t, const double* y, const PlantTerms& x, double* alpha) const;

  // The mode the switching functions' signs select at (t, r, x) (+1 for s_i ≥ 0).
  int ModeAt(double t, const VectorXd& rq, const VectorXd& rv, const VectorXd& xq, const VectorXd& xv, int current) const;

  // σ_i = sign s_i at (t, y), where a segment begins (the rates' orientation).
  void SetSwitchSigns(double t, const double* y);

  // The law's switching functions s at (t, y) (NumSwitchingFunctions() values).
  std::vector<double> SwitchingValues(double t, const double* y) const;

  // The law's modes on the two sides of s_i = 0 with the other functions' `signs`; false when
  // they are the same mode (no surface between them).
  bool SidesOf(const std::vector<int>& signs, int i, int current, int* mode_positive, int* mode_negative) const;

  // A start on a switching surface (s_i zero to rounding) takes the side the fields point to,
  // or, when both point into the surface, starts sliding on it (as 1-DOF).
  void StartMode(double t, const double* y);

  // After a jump: any sliding motion ends and the mode is the one of the signs there (a
  // mode-switch event when it changes). Returns false when switches accumulate.
  bool SelectMode(double t, const double* y);

  // Counts a mode switch, a sliding entry or exit towards the chattering limit; false when they
  // accumulate.
  bool CountSwitch(double t);

  void EndSliding(double t);

  // After a root of the switching functions or of a sliding motion's exits, at (t, y): the
  // sliding motion ends (α = 0 or 1, or another function changed the law's partition), begins
  // (both fields point into the surface that fired: Filippov), or the mode switches. Returns
  // false when switches accumulate.
  bool HandleSwitching(double t, const double* y, const int* found);

  // The law's mode becomes `mode` (a mode-switch event when it changes).
  bool SetMode(double t, int mode);

  // After a root return at *t_new: a minimum of σ_i s_i (found[6 + k + i]) that lies below zero
  // means s_i crossed its surface and came back within the step. Its first crossing after t_step
  // is located by bisection on the dense output, to rounding, and becomes a switching root there
  // (found[4 + i] = −σ_i, the side it crossed to). A minimum on its own side is no event.
  void ResolveMissedSwitch(const SegmentIntegrator& integrator, double t_step, double* t_new, std::vector<double>* y_new,
                           int* found) const;

  // Continuous law, at an integrator return: the requested input's size and whether it is
  // saturated there (the step up to t counts as saturated when it is at its end).
  void TrackRequestedInput(double t, const double* y);

  // At a stop time: the update whose delay ends now takes effect first, then a sample due now is
  // taken (so that with d = h the update of t_k lands at t_{k+1} before that sample's).
  void ServeSampleAt(double t, const double* y);

  // The held input changes (a release from contact follows in HandleStop).
  void ApplyUpdate(double t);

  // Whether a copy leaving an impact with normal velocity γ⁺ and normal acceleration a_N
  // accumulates: the next flight would rise less than zeno_height (the 1-DOF rule, in the
  // normal direction).
  bool Accumulates(double gamma_post, double normal_acceleration) const;

  // The impact of the plant at (t, y) (γ < 0), then, when its impacts accumulate, persistent contact.
  void PlantImpact(double t, double* y);

  // λ fell to zero: the plant leaves the constraint. The contact phase's drift may leave a
  // slightly inward normal velocity; it is removed (along M⁻¹Wᵀ), so that the plant does not
  // graze the constraint again within rounding of the lift-off.
  void LiftOff(double t, double* y);

  // Persistent contact: the normal velocity removed along M⁻¹Wᵀ (a plastic impact), if the
  // contact force then presses (λ ≥ 0).
  // Persistent contact from t (the normal velocity removed), whose start is `start_time`: t∞
  // after accumulated impacts (a zeno event first, as in 1 DOF), t for a start at rest. Both
  // events carry start_time as their value.
  void EnterContact(double t, double* y, double start_time, bool accumulated);

  MechanicalSample Sample(double t, const double* y) const;

  void Event(double t, EventKind kind, EventCopy copy, double value);

  // A row: to the observer when there is one, else into the result.
  void Push(MechanicalSample s);

  // After a root return at *t_new: a minimum of a gap (found[2] the plant's, or of λ in contact;
  // found[3] the integrated reference's) that lies below zero means the function crossed zero and
  // came back within the step. Its first crossing after t_step (the step's start, where the gap was
  // positive) is located by bisection on the dense output, to rounding, and becomes the event:
  // the state there, found[1] (plant) or found[0] (reference) set. A minimum above the
  // constraint is no event.
  void ResolveMissedCrossing(const SegmentIntegrator& integrator, double t_step, double* t_new,
                             std::vector<double>* y_new, int* found) const;

  const MechanicalProblem& p_;
  const SimulatorOptions& o_;
  MechanicalResult* out_;
  MechanicalObserver* const observer_;
  // The model on the current segment's piece: every law, impact and contact computation of the
  // run goes through it.
  FrozenPieceModel model_;
  const int n_;
  const bool integrated_;
  const bool affine_;
  std::unique_ptr<const ReferenceTimeBasis> basis_;  // affine only, when the reference needs it
  int piece_ = 0;  // the reference's piece on the current segment (MechanicalReference::Piece)
  bool exact_segment_ = false;  // the segment's integrator decides the roots' signs (affine, not sliding)
  bool contact_ = false;
  long j_r_ = 0;
  long flight_ = 0;  // the closed form's flight the time basis describes (affine)
  int j_x_ = 0;
  std::string model_error_;
  // Storage the right-hand side reuses (Flow; the integrated or model-driven reference's q̈).
  struct FlowWorkspace {
    PlantTerms x;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::MatrixXd B;
    VectorXd force;
  };
  mutable FlowWorkspace flow_workspace_;
  mutable AccelerationWorkspace reference_workspace_;
  struct ContactWorkspace {  // LawState's
    Eigen::MatrixXd M;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::RowVectorXd W;
    VectorXd minv_wt;
  };
  mutable ContactWorkspace contact_workspace_;
  ReferenceAt rhs_reference_;
  struct RootsWorkspace {
    VectorXd x_q, x_v, r_q, r_v, law_q, law_v;
    ReferenceAt reference;
    Eigen::RowVectorXd W;
    std::vector<double> s_dot;
  } roots_workspace_;
  SampledInput input_;
  VectorXd held_;  // the zero-order hold's input (0 before the first update)
  // Switched laws: the mode, frozen between the switching roots and jumps (continuous law) or
  // chosen from the measured state at each sample (sampled); recent switch times (chattering).
  const int num_switching_;
  const bool uses_history_;  // the law's mode follows the impact history (reference spreading)
  MechanicalImpactHistory history_;
  int mode_ = 0;
  // An ongoing sliding motion on s_function = 0 between mode_positive and mode_negative.
  struct Sliding {
    int function = -1;
    int mode_positive = 0, mode_negative = 0;
    bool active() const { return function >= 0; }
  } sliding_;
  int held_mode_ = -1;  // the sampled law's mode (−1 before the first sample, at t0)
  std::vector<double> switch_times_;
  std::vector<int> switch_sign_;  // σ_i: the sign of s_i where the current segment began
  std::string stop_reason_;       // why a switched law's run stops (solver.switching = stop)
  double first_v_ = std::numeric_limits<double>::quiet_NaN();
  double last_v_ = std::numeric_limits<double>::quiet_NaN();
  double last_v_t_ = 0.0;

  // The loop's state: the time and state, the integrators (CVODE or the exact flow, and CVODE
  // Adams for sliding motions under affine), the next output grid row t0 + grid_ · dt.
  std::chrono::steady_clock::time_point start_;
  double t_;
  std::vector<double> y_, y_new_, dense_;
  SegmentSystem system_;
  std::unique_ptr<SegmentIntegrator> integrator_owner_, sliding_owner_;
  SegmentIntegrator* integrator_ = nullptr;
  long grid_ = 1;
  long steps_ = 0;
};

}  // namespace hytrack
