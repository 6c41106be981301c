#pragma once

/// @file
/// (internal) The closed loop (7) on one segment of a hybrid run, for a model of n DOF: the
/// extended system's right-hand side with the segment's frozen mode, pieces and phase (free
/// flight, persistent contact, sliding), on the integrator's raw state. HybridRun<N> owns one.
///
/// N is the number of DOF when it is known at compile time (1: the paper's plant, whose terms
/// are then scalars) or Eigen::Dynamic. Every vector the flow works in is made once per run;
/// M(q), its factor and W are cached for the run when the model declares them constant
/// (MechanicalModel::HasConstantMassMatrix, HasLinearConstraint), so a right-hand side
/// allocates nothing and factors M at most once.

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hytrack/controllers/tracking_law.h"
#include "hytrack/models/frozen_piece_model.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/reference_flow.h"
#include "hytrack/solver/reference_time_basis.h"
#include "hytrack/solver/segment_phase.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

/// "t = …, r = (…), x = (…)" for messages: the reference's and the plant's (q, v).
std::string DescribeState(double t, const Eigen::VectorXd& reference, const Eigen::VectorXd& plant);

template <int N>
class ClosedLoopModel {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Row = Eigen::Matrix<double, 1, N>;
  using Input = Eigen::Matrix<double, N, 1>;

  /// Both copies at one time: the reference (NaN without one) with its acceleration, the plant.
  struct Copies {
    Vec r_q, r_v, r_a, q, v;
    /// An integrated reference under a time basis: u_ff from the basis's flight at the
    /// integrator's state (set by Unpack), so that the field stays affine in that state.
    Vec r_uff;
    bool uff_from_basis = false;
  };
  /// The plant's model terms at its state: M(q), h(t, q, v).
  struct Terms {
    const Mat* M = nullptr;
    Vec h;
  };

  ClosedLoopModel(const HybridProblem& problem, const SimulatorOptions& options, const ReferenceTimeBasis* basis)
      : problem_(problem),
        model_(*problem.model),
        law_(problem.law.get()),
        reference_(problem.reference.get()),
        basis_(basis),
        n_(problem.model->num_dofs()),
        m_(problem.model->num_inputs()),
        has_reference_(problem.reference != nullptr),
        integrated_(has_reference_ && problem.reference_source == ReferenceSource::kIntegrated),
        smooth_(options.switching == SwitchingRule::kSmooth),
        num_switching_(law_ != nullptr && !problem.implementation.sampled() ? law_->NumSwitchingFunctions() : 0),
        switching_reads_terms_(law_ == nullptr || law_->SwitchingFunctionsReadTerms()),
        smoothing_width_(options.smoothing_width),
        sliding_stabilization_(options.sliding_stabilization),
        contact_stabilization_(problem.contact_stabilization),
        constant_mass_(problem.model->HasConstantMassMatrix()),
        identity_input_(problem.model->HasIdentityInputMatrix()),
        linear_constraint_(problem.model->HasLinearConstraint()),
        law_breakpoints_(law_ != nullptr && std::isfinite(law_->NextBreakpoint(problem.t0 - 1.0))),
        saturated_(problem.implementation.saturated()),
        u_max_(problem.implementation.u_max),
        s_(static_cast<std::size_t>(num_switching_)),
        s_dot_(s_.size()),
        smooth_signs_(s_.size()) {
    if constexpr (N == 1) {
      if (const auto* plant = dynamic_cast<const OneDofPlant*>(problem.model.get())) plant_force_ = &plant->force();
    }
    phase_.signs.assign(s_.size(), 1);
    phase_.watched.assign(s_.size(), 1);
    phase_.sampled = problem.implementation.sampled();
    phase_.held_input = Input::Zero(m_);
    nan_ = Vec::Constant(n_, std::numeric_limits<double>::quiet_NaN());
    nan_mass_ = Mat::Constant(n_, n_, std::numeric_limits<double>::quiet_NaN());
    h_ws_.resize(n_);
    h_out_.resize(n_);
    q_ws_.resize(n_);
    v_ws_.resize(n_);
    a_ws_.resize(n_);
    uff_ws_.resize(n_);
    force_ = Vec::Zero(n_);
    free_a_ = Vec::Zero(n_);
    u_side_[0] = u_side_[1] = Input::Zero(m_);
    u_blend_ = Input::Zero(m_);
    mass_ = Mat::Zero(n_, n_);
    reference_mass_ = Mat::Zero(n_, n_);
    w_ = Row::Zero(n_);
    minv_wt_ = Vec::Zero(n_);
    law_q_ = Vec::Zero(n_);
    law_v_ = Vec::Zero(n_);
    side_a_ = Vec::Zero(n_);
    rhs_a_ = Vec::Zero(n_);
    rates_a_ = Vec::Zero(n_);
    contact_minv_wt_ = Vec::Zero(n_);
    u_applied_ = Input::Zero(m_);
    if (!identity_input_) b_ws_.resize(n_, m_);
    // Constant M: factored once for the run.
    if (constant_mass_) {
      Eigen::MatrixXd M;
      problem.model->CalcMassMatrix(problem.q0, &M);
      mass_ = M;
      reference_mass_ = M;
      constant_llt_.compute(mass_);
      if (constant_llt_.info() != Eigen::Success) {
        throw std::invalid_argument("M is not positive definite: " + FormatVector(Eigen::Map<const Eigen::VectorXd>(M.data(), M.size())));
      }
    }
    // Linear constraint: W and M⁻¹Wᵀ once (with constant M).
    if (linear_constraint_) {
      Eigen::RowVectorXd W;
      problem.model->CalcGapJacobian(problem.q0, &W);
      w_ = W;
      if (constant_mass_) {
        minv_wt_ = constant_llt_.solve(w_.transpose());
        wmw_ = w_.dot(minv_wt_);
      }
    }
  }

  int n() const { return n_; }
  int num_inputs() const { return m_; }
  /// The integrator's state: (r_q, r_v, q, v) with an integrated reference, else (q, v), and the
  /// time basis z after them when the reference needs it.
  int Size() const { return (integrated_ ? 4 : 2) * n_ + (basis_ != nullptr ? ReferenceTimeBasis::kSize : 0); }
  int PlantOffset() const { return integrated_ ? 2 * n_ : 0; }
  int BasisOffset() const { return (integrated_ ? 4 : 2) * n_; }
  bool integrated() const { return integrated_; }
  bool has_reference() const { return has_reference_; }
  bool smooth() const { return smooth_; }
  int NumSwitching() const { return num_switching_; }
  const TrackingLaw* law() const { return law_; }
  const ReferenceTimeBasis* basis() const { return basis_; }
  SegmentPhase<N>& phase() { return phase_; }
  const SegmentPhase<N>& phase() const { return phase_; }
  /// The model on the segment's piece: every law, impact and contact computation goes through it.
  const FrozenPieceModel& model() const { return model_; }
  FrozenPieceModel& model() { return model_; }
  bool linear_constraint() const { return linear_constraint_; }
  double sliding_stabilization() const { return sliding_stabilization_; }

  /// While set, the integrated reference is read from `flow` (the stacked (r_q, r_v)) instead of
  /// the integrator's state: the sliding segments method affine leaves to CVODE.
  void set_reference_flow(const ReferenceFlow* flow) { reference_flow_ = flow; }

  /// Both copies at t from the integrator's state (the reference's acceleration is not
  /// computed: ReferenceAcceleration).
  void Unpack(double t, const double* y, Copies* c) {
    const int po = PlantOffset();
    c->q = Eigen::Map<const Vec>(y + po, n_);
    c->v = Eigen::Map<const Vec>(y + po + n_, n_);
    UnpackReference(t, y, c);
  }

  /// The reference's part of Unpack alone (its flight and piece from the phase).
  [[gnu::always_inline]] inline void UnpackReference(double t, const double* y, Copies* c);

  /// Writes the copies into the integrator's state (the time basis is the caller's).
  void Pack(const Copies& c, double* y) const {
    const int po = PlantOffset();
    if (integrated_) {
      Eigen::Map<Vec>(y, n_) = c.r_q;
      Eigen::Map<Vec>(y + n_, n_) = c.r_v;
    }
    Eigen::Map<Vec>(y + po, n_) = c.q;
    Eigen::Map<Vec>(y + po + n_, n_) = c.v;
  }

  /// c->r_a: the integrated copy's M(r)⁻¹(u_ff − h(t, r)) on the segment's pieces, the closed
  /// form's own or its model acceleration, the time basis's; NaN without a reference.
  [[gnu::always_inline]] inline void ReferenceAcceleration(double t, Copies* c);

  /// M(q) (cached when constant) and h(t, q, v) on the segment's piece.
  [[gnu::always_inline]] void PlantTerms(double t, const Vec& q, const Vec& v, Terms* x) {
    if (plant_force_ != nullptr) {  // the 1-DOF plant (1): M = 1, h = −f(t, x) on the segment's piece
      x->M = &mass_;
      x->h(0) = -plant_force_->Value(t, q(0), v(0), phase_.model_piece);
      return;
    }
    if (constant_mass_) {
      x->M = &mass_;
    } else {
      FactorMass(q, &mass_, &llt_);
      x->M = &mass_;
    }
    model_.CalcBiasTerm(t, q, v, &h_out_);
    x->h = Eigen::Map<const Vec>(h_out_.data(), n_);
  }

  /// The plant's state as the law sees it: c's, and in contact the state on the constraint (the
  /// stabilisation's drift removed along M⁻¹Wᵀ: g_N and W v to first order, exactly for a
  /// linear constraint; for n = 1 exactly (0, 0) as in (2)). A law's switching functions can
  /// vanish identically there (law (12)'s V_c − V_a at x = 0), and the drift's sign must not
  /// decide them.
  [[gnu::always_inline]] inline void LawState(const Copies& c, Vec* q, Vec* v);

  /// The law's input in `mode` at (t, copies, the plant's terms), before saturation: the law's
  /// own u, or 0 without a law.
  [[gnu::always_inline]] inline void LawControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, int mode, Input* u);

  /// The law's input for `in` (the plant's state already the law's).
  LawInput MakeLawInput(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x) const {
    const double t_law = law_breakpoints_ ? std::min(std::max(t, phase_.law_from), phase_.law_to) : t;
    return LawInput(t_law, c.r_q.data(), c.r_v.data(), c.r_a.data(), q.data(), v.data(), x.M->data(), x.h.data(), n_,
                    model_, phase_.history, has_reference_);
  }

  /// u clamped to ±u_max per input.
  void Saturate(Input* u) const {
    if (saturated_) *u = u->cwiseMax(-u_max_).cwiseMin(u_max_);
  }
  bool saturated() const { return saturated_; }

  /// u in the segment's phase before saturation: the frozen mode's law, Filippov's equivalent
  /// control while sliding, or the blend of SwitchingRule::kSmooth (not when sampled).
  void RequestedControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u) {
    if (smooth_ && num_switching_ > 0) return SmoothControl(t, c, q, v, x, u);
    if (!phase_.sliding.active()) return LawControl(t, c, q, v, x, phase_.mode, u);
    SlidingControl(t, c, q, v, x, u);
  }

  /// u in the segment's phase, as applied: the held input when sampled, else the requested
  /// input saturated.
  void Control(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u) {
    if (phase_.sampled) {
      *u = phase_.held_input;  // saturated when it was computed
      return;
    }
    RequestedControl(t, c, q, v, x, u);
    Saturate(u);
  }

  /// The plant's acceleration under u at the terms x (at the law's state q, v in contact) and,
  /// in contact, the stabilised contact force λ = (−2αγ − α² g_N − W M⁻¹(B u − h) − Ẇ v)/(W M⁻¹Wᵀ)
  /// from c's drift (α = 0 on an exact segment, whose flow keeps g_N and γ).
  [[gnu::always_inline]] inline void Acceleration(const Copies& c, const Vec& q, const Vec& v, const Terms& x, const Input& u, Vec* a, double* lambda);

  /// The normal acceleration γ̇ = W a + Ẇ v of the free flow (no contact force) under the
  /// phase's input at (t, c): the impact accumulation rule's.
  double NormalAcceleration(double t, Copies* c);

  /// The contact force λ at (t, c) in the segment's phase (0 off contact), with u; it evaluates
  /// the field at c (FieldOfLastRates).
  double ContactForce(double t, Copies* c, Input* u = nullptr);

  /// The segment's field at the copies c: c->r_a (the reference's v̇), *a (the plant's v̇), the
  /// contact force and the input applied. The law's state and the terms it saw stay available
  /// (law_q(), law_v(), terms()) until the next call.
  void Derivatives(double t, Copies* c, Vec* a, double* lambda = nullptr, Input* u = nullptr) {
    ReferenceAcceleration(t, c);
    LawState(*c, &law_q_, &law_v_);
    PlantTerms(t, law_q_, law_v_, &terms_);
    Input& applied = u != nullptr ? *u : u_applied_;
    Control(t, *c, law_q_, law_v_, terms_, &applied);
    Acceleration(*c, law_q_, law_v_, terms_, applied, a, lambda);
  }
  const Vec& law_q() const { return law_q_; }
  const Vec& law_v() const { return law_v_; }
  const Terms& terms() const { return terms_; }

  /// The same with the law in mode `mode` (no sliding, no blend), saturated.
  void ModeDerivatives(double t, Copies* c, int mode, Vec* a);

  /// ṡ_i along the fields of m₊ and m₋ (their saturated inputs in u_side(0), u_side(1)); false
  /// when the law gives no SwitchingRates. In contact both fields leave the plant on the
  /// constraint, so their rates differ only through the law's own terms.
  bool RatesAcross(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, int i, int mode_positive,
                   int mode_negative, SurfaceRates* rates);
  /// The inputs of the last RatesAcross (side 0: m₊, 1: m₋).
  const Input& u_side(int side) const { return u_side_[side]; }

  /// The rates across the surface of the phase's sliding motion at (t, c).
  SurfaceRates SlidingRates(double t, Copies* c);

  /// The law's switching functions at (t, c, q, v); valid until the next call.
  const std::vector<double>& SwitchingFunctions(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x) {
    const LawInput in = MakeLawInput(t, c, q, v, x);
    law_->SwitchingFunctions(in, s_.data());
    return s_;
  }

  /// The switching functions at (t, c), the reference's acceleration and the law's state
  /// computed here.
  const std::vector<double>& SwitchingFunctionsAt(double t, Copies* c) {
    LawState(*c, &law_q_, &law_v_);
    if (!switching_reads_terms_) {  // the law reads (t, r, x) only: no accelerations, M or h
      const double t_law = law_breakpoints_ ? std::min(std::max(t, phase_.law_from), phase_.law_to) : t;
      law_->SwitchingFunctions(LawInput(t_law, c->r_q.data(), c->r_v.data(), nan_.data(), law_q_.data(), law_v_.data(),
                                        nan_mass_.data(), nan_.data(), n_, model_, phase_.history, has_reference_),
                               s_.data());
      return s_;
    }
    ReferenceAcceleration(t, c);
    Terms x;
    PlantTerms(t, law_q_, law_v_, &x);
    return SwitchingFunctions(t, *c, law_q_, law_v_, x);
  }

  /// The switching functions and, when the law gives them, their rates ṡ along the segment's
  /// field at (t, c), computed from one evaluation of the field. Returns whether the rates are
  /// given; s stays valid until the next call.
  bool SwitchingValuesAndRates(double t, Copies* c, const std::vector<double>** s, std::vector<double>* s_dot);

  /// ẏ at c's state from the field the last SwitchingValuesAndRates(t, c) or ContactForce(t, c)
  /// computed: what
  /// RightHandSide(t, y) gives for the y that c was unpacked from, without a second evaluation.
  /// 0, or −1 with the reason in error().
  int FieldOfLastRates(double t, const Copies& c, const double* y, double* ydot);
  /// ẏ from the copies c (with their r_a) and the plant's acceleration a: 0, or −1 with the
  /// reason in error() when it is not finite.
  int WriteField(double t, const Copies& c, const Vec& a, const double* y, double* ydot);

  /// The law's Lyapunov function in `mode` at (t, c) (NaN without one).
  double Lyapunov(double t, Copies* c, int mode);

  /// ẏ = F(t, y) on raw arrays: 0, or −1 with the reason in error().
  int RightHandSide(double t, const double* y, double* ydot) {
    try {
      Unpack(t, y, &rhs_);
      Derivatives(t, &rhs_, &rhs_a_);
      return WriteField(t, rhs_, rhs_a_, y, ydot);
    } catch (const std::exception& e) {
      error_ = std::string("the model threw in the right-hand side: ") + e.what();
      return -1;
    }
  }

  /// g_N and W of the model at q.
  double Gap(const Vec& q) const { return plant_force_ != nullptr ? q(0) : model_.CalcGap(q); }
  void GapJacobian(const Vec& q, Row* W) {
    if (linear_constraint_) {
      *W = w_;
      return;
    }
    model_.CalcGapJacobian(q, &w_ws_);
    *W = w_ws_;
  }
  double NormalVelocity(const Vec& q, const Vec& v) {
    Row W;
    GapJacobian(q, &W);
    return W.dot(v);
  }

  /// Newton's law (1b) in n DOF at (q, v⁻): v⁺ = v⁻ − (1 + ε) M⁻¹Wᵀ(W M⁻¹Wᵀ)⁻¹ W v⁻, and q
  /// moved onto the constraint along M⁻¹Wᵀ (g_N = 0 to rounding; exactly for the 1-DOF plant).
  /// Returns γ⁻. @throws std::invalid_argument when W vanishes.
  double Impact(Vec* q, Vec* v, double restitution);

  std::string Describe(double t, const Copies& c) const {
    Eigen::VectorXd r(2 * n_), x(2 * n_);
    r << c.r_q, c.r_v;
    x << c.q, c.v;
    return DescribeState(t, has_reference_ ? r : Eigen::VectorXd(), x);
  }

  /// The last failure of the model (a throw, a NaN), or "".
  const std::string& error() const { return error_; }
  void set_error(const std::string& error) { error_ = error; }

 private:
  void FactorMass(const Vec& q, Mat* M, Eigen::LLT<Mat>* llt) {
    model_.CalcMassMatrix(q, &m_ws_);
    *M = m_ws_;
    llt->compute(*M);
    if (llt->info() != Eigen::Success) ThrowNotPositiveDefinite(q);
  }

  void SmoothControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u);
  // Utkin's equivalent control on the phase's sliding surface.
  void SlidingControl(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x, Input* u);
  // The error paths, out of line so that the evaluations they guard stay small.
  [[noreturn, gnu::cold]] void ThrowNotFinite(double t, const Copies& c, const Vec& q, const Vec& v, const Terms& x,
                                   const Input& u) const;
  [[gnu::cold]] int FieldNotFinite(double t, const Copies& c);
  [[noreturn, gnu::cold]] static void ThrowNotPositiveDefinite(const Vec& q);

  const HybridProblem& problem_;
  FrozenPieceModel model_;
  // The paper's plant (1) at n = 1: its force, evaluated directly (M = 1, h = −f, g_N = x1), the
  // same numbers as through the model's interface without its layers; null for any other model.
  const Force* plant_force_ = nullptr;
  const TrackingLaw* law_;
  const Reference* reference_;
  const ReferenceTimeBasis* basis_;
  const int n_, m_;
  const bool has_reference_, integrated_, smooth_;
  const int num_switching_;
  const bool switching_reads_terms_;  // the law's switching functions read r_a, M or h
  const double smoothing_width_, sliding_stabilization_, contact_stabilization_;
  const bool constant_mass_, identity_input_, linear_constraint_, law_breakpoints_, saturated_;
  const Eigen::VectorXd u_max_;
  SegmentPhase<N> phase_;
  const ReferenceFlow* reference_flow_ = nullptr;
  // The run's constants (M, its factor, W, M⁻¹Wᵀ, W M⁻¹Wᵀ when the model declares them).
  Mat mass_, reference_mass_, contact_mass_, nan_mass_;
  Eigen::LLT<Mat> constant_llt_, llt_, reference_llt_, contact_llt_;
  Row w_;
  Vec minv_wt_, contact_minv_wt_;
  double wmw_ = 1.0;
  // Workspaces: the model's outputs, and the flow's intermediate vectors.
  Eigen::VectorXd h_ws_, h_out_, q_ws_, v_ws_, a_ws_, uff_ws_;
  Eigen::MatrixXd basis_mass_;  // M at the basis's flight (an integrated reference under a basis)
  Eigen::MatrixXd m_ws_, b_ws_;
  Eigen::RowVectorXd w_ws_;
  Vec nan_, force_, free_a_, side_a_, law_q_, law_v_, rhs_a_, rates_a_;
  Input u_side_[2], u_blend_, u_applied_;
  Terms terms_;
  Copies rhs_;
  std::vector<double> s_, s_dot_;
  std::vector<int> smooth_signs_;
  std::string error_;
};

}  // namespace hytrack

#include "hytrack/solver/closed_loop_model-inl.h"
