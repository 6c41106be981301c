#include "hytrack/solver/mechanical_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/affine_flow_integrator.h"
#include "hytrack/solver/cvode_integrator.h"
#include "hytrack/solver/event_coincidence.h"
#include "hytrack/solver/mechanical_observer.h"
#include "hytrack/solver/sampled_input.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {
namespace {

using Eigen::VectorXd;

// The reference's time basis of the exact integrator: z = (1, s, s², …, s⁵) with s = τ/T, τ the
// time since the current flight began and T the period, ż_0 = 0, ż_k = (k/T) z_{k−1}. The
// quintic flights are linear in z, so a closed loop that is affine in the state with them stays
// affine and time-invariant.
constexpr int kBasis = 6;

// One run: the layout of y, the frozen mode, the counters and the callbacks' view of them.
// y = (r_q, r_v, x_q, x_v) with the integrated reference, (x_q, x_v) with its closed form, and
// under method affine the time basis z after them.
class Run {
 public:
  Run(const MechanicalProblem& p, const SimulatorOptions& o, MechanicalResult* out, MechanicalObserver* observer)
      : p_(p), o_(o), out_(out), observer_(observer), n_(p.model->num_dofs()),
        integrated_(p.reference_source == ReferenceSource::kIntegrated),
        affine_(o.method == IntegrationMethod::kAffine),
        input_(p.t0, p.implementation.sample_period, p.implementation.delay,
               p.implementation.noise_std, p.implementation.seed),
        held_(VectorXd::Zero(p.model->num_inputs())),
        num_switching_(p.implementation.sample_period > 0.0 ? 0 : p.law->NumSwitchingFunctions()),
        uses_history_(p.law->UsesImpactHistory()) {
    if (affine_) {
      // FromBasis's matrices, once per run: column k of each multiplies z_k.
      const Eigen::MatrixXd& c = p_.reference->coefficients();
      const double T = p_.reference->options().period;
      basis_q_ = basis_v_ = basis_a_ = Eigen::MatrixXd::Zero(n_, kBasis);
      for (int k = 0; k < kBasis; ++k) {
        basis_q_.col(k) = c.col(k) * std::pow(T, k);
        if (k >= 1) basis_v_.col(k - 1) = c.col(k) * (k * std::pow(T, k - 1));
        if (k >= 2) basis_a_.col(k - 2) = c.col(k) * (k * (k - 1) * std::pow(T, k - 2));
      }
    }
  }

  int size() const { return (integrated_ ? 4 : 2) * n_ + (affine_ ? kBasis : 0); }
  int plant_offset() const { return integrated_ ? 2 * n_ : 0; }
  int basis_offset() const { return (integrated_ ? 4 : 2) * n_; }

  // The reference at (t, y): (q, v) and its acceleration.
  void Reference(double t, const double* y, VectorXd* q, VectorXd* v, VectorXd* a) const {
    if (integrated_) {
      *q = Eigen::Map<const VectorXd>(y, n_);
      *v = Eigen::Map<const VectorXd>(y + n_, n_);
      *a = Acceleration(*p_.model, t, *q, *v, Feedforward(t, y), false);
    } else if (affine_) {
      FromBasis(y + basis_offset(), q, v, a);
    } else {
      p_.reference->EvaluateOnFlight(t, j_r_, q, v, a);
    }
  }

  // u_ff of the closed form, at t or (affine) from the time basis in y: M q̈ + h of the flight.
  VectorXd Feedforward(double t, const double* y) const {
    if (!affine_) return p_.reference->Feedforward(t);
    VectorXd q, v, a;
    FromBasis(y + basis_offset(), &q, &v, &a);
    Eigen::MatrixXd M;
    VectorXd h;
    p_.model->CalcMassMatrix(q, &M);
    p_.model->CalcBiasTerm(t, q, v, &h);
    return M * a + h;
  }

  // The flight's (q, v, q̈) as linear functions of the basis z_k = (τ/T)^k (normalised by the
  // period T, which keeps ‖A‖ and with it the number of exact steps small):
  // Σ c_k T^k z_k, Σ k c_k T^(k−1) z_{k−1}, Σ k (k − 1) c_k T^(k−2) z_{k−2}.
  void FromBasis(const double* z, VectorXd* q, VectorXd* v, VectorXd* a) const {
    const Eigen::Map<const VectorXd> basis(z, kBasis);
    *q = basis_q_ * basis;
    *v = basis_v_ * basis;
    *a = basis_a_ * basis;
  }

  // The basis at time t on the current flight, exact powers of τ/T (set at every restart, so it
  // never drifts).
  void SetBasis(double t, double* y) const {
    if (!affine_) return;
    const PeriodicReferenceOptions& o = p_.reference->options();
    const double s = (t - o.t0 - static_cast<double>(flight_) * o.period) / o.period;
    double power = 1.0;
    for (int k = 0; k < kBasis; ++k, power *= s) y[basis_offset() + k] = power;
  }

  // The end of the flight the basis describes: a stop of the integrated reference under affine
  // (the closed form's flights end at its impacts, which are stops anyway).
  double FlightEnd() const { return p_.reference->ImpactTime(flight_); }

  VectorXd Plant(const double* y, int part) const { return Eigen::Map<const VectorXd>(y + plant_offset() + part, n_); }

  // The plant's acceleration at (t, y), with the law's input `u` and, in contact, the
  // stabilised contact force λ = −(W M⁻¹(B u − h) + Ẇ v + 2αγ + α² g_N) / (W M⁻¹Wᵀ). M(x) and
  // h(t, x) are computed once and shared with the law (PlantTerms).
  VectorXd Flow(double t, const double* y, VectorXd* u_out, double* lambda) const {
    PlantTerms x = Terms(t, Plant(y, 0), Plant(y, n_));
    const VectorXd u = implementation().sampled() ? held_
                       : sliding_.active()       ? SlidingInput(t, y, x, nullptr)
                                                 : Saturate(LawInput(t, y, x, mode_));
    const Eigen::LLT<Eigen::MatrixXd> llt(x.M);
    if (llt.info() != Eigen::Success) {
      throw std::runtime_error("M(q) is not positive definite at q = " + FormatVector(x.q) + ", t = " + FormatShortest(t));
    }
    Eigen::MatrixXd B;
    p_.model->CalcInputMatrix(x.q, &B);
    VectorXd force = B * u - x.h;
    double l = 0.0;
    if (contact_) {
      Eigen::RowVectorXd W;
      p_.model->CalcGapJacobian(x.q, &W);
      const double a = p_.contact_stabilization;
      const double target = -2.0 * a * W.dot(x.v) - a * a * p_.model->CalcGap(x.q);
      l = (target - W.dot(llt.solve(force)) - p_.model->CalcGapBias(x.q, x.v)) / W.dot(llt.solve(W.transpose()));
      force += W.transpose() * l;
    }
    if (lambda != nullptr) *lambda = l;
    if (u_out != nullptr) *u_out = u;
    return llt.solve(force);
  }

  const MechanicalImplementation& implementation() const { return p_.implementation; }

  // M(q) and h(t, q, v) of the plant at (q, v), for the flow and the law.
  PlantTerms Terms(double t, const VectorXd& q, const VectorXd& v) const {
    PlantTerms x;
    x.q = q;
    x.v = v;
    p_.model->CalcMassMatrix(x.q, &x.M);
    p_.model->CalcBiasTerm(t, x.q, x.v, &x.h);
    x.history = &history_;
    return x;
  }

  // What the law asks for at time t with the reference of y and the plant (measured) in `x`.
  VectorXd LawInput(double t, const double* y, const PlantTerms& x, int mode) const {
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    const VectorXd u = p_.law->ControlInMode(*p_.model, t, rq, rv, ra, x, mode);
    if (!u.allFinite()) {
      throw std::runtime_error("law '" + p_.law->Name() + "' returned u = " + FormatVector(u) + " at t = " + FormatShortest(t));
    }
    return u;
  }

  // |u_i| ≤ u_max_i.
  VectorXd Saturate(const VectorXd& u) const {
    if (!implementation().saturated()) return u;
    return u.cwiseMax(-implementation().u_max).cwiseMin(implementation().u_max);
  }

  // ṡ_i along the fields of modes m₊ and m₋ at (t, y) (the free flow, the saturated inputs),
  // and the inputs; false when the law gives no rates.
  bool RatesAcross(double t, const double* y, const PlantTerms& x, int i, int mode_positive, int mode_negative,
                   SurfaceRates* rates, VectorXd* u_positive, VectorXd* u_negative) const {
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    Eigen::MatrixXd B;
    p_.model->CalcInputMatrix(x.q, &B);
    const Eigen::LLT<Eigen::MatrixXd> llt(x.M);
    std::vector<double> s_dot(static_cast<std::size_t>(p_.law->NumSwitchingFunctions()));
    double* out[2] = {&rates->positive, &rates->negative};
    VectorXd* inputs[2] = {u_positive, u_negative};
    const int modes[2] = {mode_positive, mode_negative};
    for (int side = 0; side < 2; ++side) {
      *inputs[side] = Saturate(LawInput(t, y, x, modes[side]));
      const VectorXd a = llt.solve(B * *inputs[side] - x.h);
      if (!p_.law->SwitchingRates(*p_.model, t, rq, rv, ra, x.q, x.v, a, s_dot.data())) return false;
      *out[side] = s_dot[static_cast<std::size_t>(i)];
    }
    return true;
  }

  // Filippov's input on the surface of sliding_ (Utkin's equivalent control), α stabilised
  // against drift (SlidingWeight); α is returned through `alpha`.
  VectorXd SlidingInput(double t, const double* y, const PlantTerms& x, double* alpha) const {
    SurfaceRates rates;
    VectorXd u_positive, u_negative;
    RatesAcross(t, y, x, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates, &u_positive, &u_negative);
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    std::vector<double> s(static_cast<std::size_t>(num_switching_));
    p_.law->SwitchingFunctions(*p_.model, t, rq, rv, x.q, x.v, s.data());
    double a = SlidingWeight(s[static_cast<std::size_t>(sliding_.function)], rates, o_.sliding_stabilization);
    if (!std::isfinite(a)) a = 0.5;
    if (alpha != nullptr) *alpha = a;
    const double w = std::clamp(a, 0.0, 1.0);
    return w * u_positive + (1.0 - w) * u_negative;
  }

  // The mode the switching functions' signs select at (t, r, x) (+1 for s_i ≥ 0).
  int ModeAt(double t, const VectorXd& rq, const VectorXd& rv, const VectorXd& xq, const VectorXd& xv) const {
    const int k = p_.law->NumSwitchingFunctions();
    if (k == 0) return 0;
    std::vector<double> s(static_cast<std::size_t>(k));
    std::vector<int> signs(s.size());
    p_.law->SwitchingFunctions(*p_.model, t, rq, rv, xq, xv, s.data());
    for (std::size_t i = 0; i < s.size(); ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
    return p_.law->ModeFromSigns(signs.data());
  }

  // σ_i = sign s_i at (t, y), where a segment begins (the rates' orientation).
  void SetSwitchSigns(double t, const double* y) {
    if (num_switching_ == 0) return;
    const std::vector<double> s = SwitchingValues(t, y);
    switch_sign_.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) switch_sign_[i] = s[i] >= 0.0 ? 1 : -1;
  }

  // The law's switching functions s at (t, y) (NumSwitchingFunctions() values).
  std::vector<double> SwitchingValues(double t, const double* y) const {
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    std::vector<double> s(static_cast<std::size_t>(p_.law->NumSwitchingFunctions()));
    p_.law->SwitchingFunctions(*p_.model, t, rq, rv, Plant(y, 0), Plant(y, n_), s.data());
    return s;
  }

  // The law's modes on the two sides of s_i = 0 with the other functions' `signs`; false when
  // they are the same mode (no surface between them).
  bool SidesOf(const std::vector<int>& signs, int i, int* mode_positive, int* mode_negative) const {
    std::vector<int> side = signs;
    side[static_cast<std::size_t>(i)] = 1;
    *mode_positive = p_.law->ModeFromSigns(side.data());
    side[static_cast<std::size_t>(i)] = -1;
    *mode_negative = p_.law->ModeFromSigns(side.data());
    return *mode_positive != *mode_negative;
  }

  // A start on a switching surface (s_i zero to rounding) takes the side the fields point to,
  // or, when both point into the surface, starts sliding on it (as 1-DOF).
  void StartMode(double t, const double* y) {
    if (uses_history_) mode_ = p_.law->HistoryMode(t, history_);
    if (num_switching_ == 0) return;
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    const VectorXd xq = Plant(y, 0), xv = Plant(y, n_);
    const std::vector<double> s = SwitchingValues(t, y);
    std::vector<int> signs(s.size());
    double scale = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      signs[i] = s[i] >= 0.0 ? 1 : -1;
      scale = std::max(scale, std::abs(s[i]));
    }
    const double V = p_.law->Lyapunov(*p_.model, t, rq, rv, xq, xv, 0);
    const double zero = 64.0 * std::numeric_limits<double>::epsilon() * (std::isfinite(V) ? std::max(V, scale) : scale);
    for (int i = 0; i < num_switching_ && !implementation().sampled(); ++i) {
      int mode_positive = 0, mode_negative = 0;
      if (std::abs(s[static_cast<std::size_t>(i)]) > zero || !SidesOf(signs, i, &mode_positive, &mode_negative)) continue;
      SurfaceRates rates;
      VectorXd up, um;
      if (!RatesAcross(t, y, Terms(t, xq, xv), i, mode_positive, mode_negative, &rates, &up, &um)) continue;
      if (ClassifySurface(rates) == SurfaceKind::kAttractive && !contact_ && o_.switching == SwitchingRule::kFilippov) {
        sliding_ = Sliding{i, mode_positive, mode_negative};
        mode_ = mode_positive;
        Event(t, EventKind::kSlidingStart, EventCopy::kNone, static_cast<double>(i));
        return;
      }
      signs[static_cast<std::size_t>(i)] = rates.positive > 0.0 ? 1 : -1;  // the side the flow goes to
    }
    mode_ = p_.law->ModeFromSigns(signs.data());
  }

  // After a jump: any sliding motion ends and the mode is the one of the signs there (a
  // mode-switch event when it changes). Returns false when switches accumulate.
  bool SelectMode(double t, const double* y) {
    if (uses_history_ && !implementation().sampled()) return SetMode(t, p_.law->HistoryMode(t, history_));
    if (num_switching_ == 0) return true;
    const std::vector<double> s = SwitchingValues(t, y);
    std::vector<int> signs(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
    EndSliding(t);  // a jump ends a sliding motion
    const int mode = p_.law->ModeFromSigns(signs.data());
    if (mode == mode_) return true;
    SetMode(t, mode);
    return CountSwitch(t);
  }

  // Counts a mode switch, a sliding entry or exit towards the chattering limit; false when they
  // accumulate.
  bool CountSwitch(double t) {
    switch_times_.push_back(t);
    const std::size_t limit = static_cast<std::size_t>(o_.chattering_switches);
    if (switch_times_.size() <= limit) return true;
    switch_times_.erase(switch_times_.begin(), switch_times_.end() - static_cast<long>(limit) - 1);
    return t - switch_times_.front() > o_.chattering_window;
  }

  void EndSliding(double t) {
    if (!sliding_.active()) return;
    Event(t, EventKind::kSlidingEnd, EventCopy::kNone, static_cast<double>(sliding_.function));
    sliding_ = Sliding();
  }

  // After a root of the switching functions or of a sliding motion's exits, at (t, y): the
  // sliding motion ends (α = 0 or 1, or another function changed the law's partition), begins
  // (both fields point into the surface that fired: Filippov), or the mode switches. Returns
  // false when switches accumulate.
  bool HandleSwitching(double t, const double* y, const int* found) {
    const VectorXd xq = Plant(y, 0), xv = Plant(y, n_);
    const std::vector<double> s = SwitchingValues(t, y);
    std::vector<int> signs(s.size());
    bool fired = false;
    for (int i = 0; i < num_switching_; ++i) {
      const int crossed = found[4 + i];
      fired = fired || (crossed != 0 && i != sliding_.function);
      signs[static_cast<std::size_t>(i)] = crossed != 0 ? (crossed > 0 ? 1 : -1) : (s[static_cast<std::size_t>(i)] >= 0.0 ? 1 : -1);
    }
    if (sliding_.active()) {
      const int i = sliding_.function;
      const bool leave_positive = found[4 + num_switching_] != 0, leave_negative = found[5 + num_switching_] != 0;
      if (!leave_positive && !leave_negative) {
        // Another function crossed: the motion goes on unless the modes on the surface's two
        // sides change (law (12): γ_r changing sign selects the other surface).
        int mode_positive = 0, mode_negative = 0;
        SidesOf(signs, i, &mode_positive, &mode_negative);
        if (!fired || (mode_positive == sliding_.mode_positive && mode_negative == sliding_.mode_negative)) return true;
      }
      int side = leave_positive ? 1 : -1;
      if (!leave_positive && !leave_negative) {  // the partition changed: s_i takes F₊'s side
        SurfaceRates rates;
        VectorXd up, um;
        RatesAcross(t, y, Terms(t, xq, xv), i, sliding_.mode_positive, sliding_.mode_negative, &rates, &up, &um);
        side = rates.positive >= 0.0 ? 1 : -1;
      }
      EndSliding(t);
      signs[static_cast<std::size_t>(i)] = side;
      return SetMode(t, p_.law->ModeFromSigns(signs.data())) && CountSwitch(t);
    }
    if (!contact_) {
      for (int i = 0; i < num_switching_; ++i) {
        int mode_positive = 0, mode_negative = 0;
        if (found[4 + i] == 0 || !SidesOf(signs, i, &mode_positive, &mode_negative)) continue;
        SurfaceRates rates;
        VectorXd up, um;
        if (!RatesAcross(t, y, Terms(t, xq, xv), i, mode_positive, mode_negative, &rates, &up, &um) ||
            ClassifySurface(rates) != SurfaceKind::kAttractive) {
          continue;
        }
        if (o_.switching == SwitchingRule::kStop) {
          std::ostringstream m;
          m << "a sliding motion begins on the switching surface s_" << i << " = 0 between modes " << mode_positive << " and "
            << mode_negative << " (ds/dt = " << rates.positive << " and " << rates.negative << ") at t = " << FormatShortest(t)
            << "; solver.switching = stop ends the run here";
          stop_reason_ = m.str();
          return false;
        }
        sliding_ = Sliding{i, mode_positive, mode_negative};
        mode_ = mode_positive;  // recorded as the mode on the side s_i > 0 (as 1-DOF)
        Event(t, EventKind::kSlidingStart, EventCopy::kNone, static_cast<double>(i));
        return CountSwitch(t);
      }
    }
    const int mode = p_.law->ModeFromSigns(signs.data());
    return mode == mode_ || (SetMode(t, mode) && CountSwitch(t));
  }

  // The law's mode becomes `mode` (a mode-switch event when it changes).
  bool SetMode(double t, int mode) {
    if (mode == mode_) return true;
    mode_ = mode;
    Event(t, EventKind::kModeSwitch, EventCopy::kNone, static_cast<double>(mode));
    return true;
  }

  // Continuous law, at an integrator return: the requested input's size and whether it is
  // saturated there (the step up to t counts as saturated when it is at its end).
  void TrackRequestedInput(double t, const double* y) {
    const VectorXd u = LawInput(t, y, Terms(t, Plant(y, 0), Plant(y, n_)), mode_);
    out_->u_requested_max = std::max(out_->u_requested_max, u.lpNorm<Eigen::Infinity>());
    input_.TrackContinuous(t, implementation().saturated() && Saturate(u) != u);
  }

  // At a stop time: the update whose delay ends now takes effect first, then a sample due now is
  // taken (so that with d = h the update of t_k lands at t_{k+1} before that sample's).
  void ServeSampleAt(double t, const double* y) {
    if (input_.UpdateDueAt(t, Coincidence(t))) ApplyUpdate(t, y);
    if (!input_.SampleDueAt(t, Coincidence(t))) return;
    // u_k = law(t_k, r(t_k), x̃(t_k)), x̃ = x + noise, M and h at x̃; saturated; acts at t_k + d.
    VectorXd state(2 * n_);
    state << Plant(y, 0), Plant(y, n_);
    const VectorXd measured = input_.Measure(state);
    // A sampled switched law reads its mode from the measured state, as a rig would.
    VectorXd rq, rv, ra;
    Reference(t, y, &rq, &rv, &ra);
    held_mode_ = uses_history_ ? p_.law->HistoryMode(t, history_)
                               : ModeAt(t, rq, rv, measured.head(n_), measured.tail(n_));
    const VectorXd u = LawInput(t, y, Terms(t, measured.head(n_), measured.tail(n_)), held_mode_);
    out_->u_requested_max = std::max(out_->u_requested_max, u.lpNorm<Eigen::Infinity>());
    SampledInput::Update update;
    update.u = Saturate(u);
    update.saturated = update.u != u;
    input_.Schedule(t, update);
    if (implementation().delay == 0.0) ApplyUpdate(t, y);
  }

  // The held input changes; in contact it may release the plant at once (λ < 0).
  void ApplyUpdate(double t, const double* y) {
    held_ = input_.Apply(t).u;
    if (!contact_) return;
    double lambda = 0.0;
    Flow(t, y, nullptr, &lambda);
    if (lambda < 0.0) {
      contact_ = false;
      Event(t, EventKind::kLiftOff, EventCopy::kPlant, 0.0);
    }
  }

  // λ̇ in contact, by a central difference along the flow (λ depends on t through the law too).
  double ContactForceRate(double t, const double* y) const {
    const int m = size();
    std::vector<double> ydot(static_cast<std::size_t>(m)), plus(ydot.size()), minus(ydot.size());
    if (Rhs(t, y, ydot.data(), const_cast<Run*>(this)) != 0) throw std::runtime_error(model_error_);
    const double h = 1e-7 * std::max(1.0, std::abs(t));
    for (int i = 0; i < m; ++i) {
      plus[static_cast<std::size_t>(i)] = y[i] + h * ydot[static_cast<std::size_t>(i)];
      minus[static_cast<std::size_t>(i)] = y[i] - h * ydot[static_cast<std::size_t>(i)];
    }
    double l_plus = 0.0, l_minus = 0.0;
    Flow(t + h, plus.data(), nullptr, &l_plus);
    Flow(t - h, minus.data(), nullptr, &l_minus);
    return (l_plus - l_minus) / (2.0 * h);
  }

  // The normal acceleration γ̇ = W v̇ + Ẇ v of the plant's free flow at (t, y).
  double NormalAcceleration(double t, const double* y) const {
    const VectorXd q = Plant(y, 0), v = Plant(y, n_);
    Eigen::RowVectorXd W;
    p_.model->CalcGapJacobian(q, &W);
    return W.dot(Flow(t, y, nullptr, nullptr)) + p_.model->CalcGapBias(q, v);
  }

  static int Rhs(double t, const double* y, double* ydot, void* data) {
    Run& run = *static_cast<Run*>(data);
    try {
      const int n = run.n_;
      if (run.integrated_) {
        VectorXd rq, rv, ra;
        run.Reference(t, y, &rq, &rv, &ra);
        Eigen::Map<VectorXd>(ydot, n) = rv;
        Eigen::Map<VectorXd>(ydot + n, n) = ra;
      }
      const VectorXd a = run.Flow(t, y, nullptr, nullptr);
      Eigen::Map<VectorXd>(ydot + run.plant_offset(), n) = run.Plant(y, n);
      Eigen::Map<VectorXd>(ydot + run.plant_offset() + n, n) = a;
      if (run.affine_) {
        const double* z = y + run.basis_offset();
        double* dz = ydot + run.basis_offset();
        dz[0] = 0.0;
        const double T = run.p_.reference->options().period;
        for (int k = 1; k < kBasis; ++k) dz[k] = k * z[k - 1] / T;
      }
      if (!a.allFinite()) {
        run.model_error_ = "the plant's acceleration is not finite at t = " + FormatShortest(t);
        return -1;
      }
      return 0;
    } catch (const std::exception& e) {
      run.model_error_ = e.what();
      return -1;
    }
  }

  // g_0: the reference's gap (integrated only); g_1: the plant's gap, or λ in contact. Under
  // CVODE also their rates (g_2 the plant's normal velocity, or λ̇ in contact; g_3 the integrated
  // reference's normal velocity), watched rising through 0: a minimum of a gap or of λ, where a
  // dip below zero shorter than a step is found (the step-end sign check of g_0, g_1 cannot see
  // it). The exact integrator decides the signs itself: there they are constant.
  static int Roots(double t, const double* y, double* g, void* data) {
    Run& run = *static_cast<Run*>(data);
    try {
      g[0] = run.integrated_ ? run.p_.model->CalcGap(Eigen::Map<const VectorXd>(y, run.n_)) : 1.0;
      if (run.contact_) {
        run.Flow(t, y, nullptr, &g[1]);  // λ
      } else {
        g[1] = run.p_.model->CalcGap(run.Plant(y, 0));
      }
      if (run.num_switching_ > 0) {
        VectorXd rq, rv, ra;
        run.Reference(t, y, &rq, &rv, &ra);
        run.p_.law->SwitchingFunctions(*run.p_.model, t, rq, rv, run.Plant(y, 0), run.Plant(y, run.n_), g + 4);
        // Sliding: its surface is not watched (s_i stays 0); α falling to 0 or 1 − α to 0 ends it.
        double* exits = g + 4 + run.num_switching_;
        exits[0] = exits[1] = 1.0;
        // Under CVODE the rates σ_i ṡ_i (σ_i the sign s_i had where the segment began), watched
        // rising through 0: a minimum of σ_i s_i, where a dip across the surface and back within
        // one step is found (as for the gaps). The exact integrator decides the signs itself.
        double* rates = g + 6 + run.num_switching_;
        std::fill(rates, rates + run.num_switching_, 1.0);
        if (!run.exact_segment_ && !run.switch_sign_.empty()) {
          const VectorXd xq = run.Plant(y, 0), xv = run.Plant(y, run.n_);
          const VectorXd xa = run.Flow(t, y, nullptr, nullptr);
          std::vector<double> s_dot(static_cast<std::size_t>(run.num_switching_));
          if (run.p_.law->SwitchingRates(*run.p_.model, t, rq, rv, ra, xq, xv, xa, s_dot.data())) {
            for (int i = 0; i < run.num_switching_; ++i) {
              if (i != run.sliding_.function) rates[i] = run.switch_sign_[static_cast<std::size_t>(i)] * s_dot[static_cast<std::size_t>(i)];
            }
          }
        }
        if (run.sliding_.active()) {
          // α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋) reaches 1 where ṡ₊ + k s = 0 (F₊ turns away: leave into
          // s_i > 0) and 0 where ṡ₋ + k s = 0 (leave into s_i < 0). Those two are watched, not
          // α itself: they are smooth where α, a ratio, can spike within a step.
          const int i = run.sliding_.function;
          SurfaceRates across;
          VectorXd up, um;
          run.RatesAcross(t, y, run.Terms(t, run.Plant(y, 0), run.Plant(y, run.n_)), i, run.sliding_.mode_positive,
                          run.sliding_.mode_negative, &across, &up, &um);
          const double ks = run.o_.sliding_stabilization * g[4 + i];
          exits[0] = -(across.positive + ks);
          exits[1] = across.negative + ks;
          g[4 + i] = 1.0;
        }
      }
      g[2] = g[3] = 1.0;
      if (!run.exact_segment_) {
        Eigen::RowVectorXd W;
        if (run.contact_) {
          g[2] = run.ContactForceRate(t, y);
        } else {
          run.p_.model->CalcGapJacobian(run.Plant(y, 0), &W);
          g[2] = W.dot(run.Plant(y, run.n_));
        }
        if (run.integrated_) {
          run.p_.model->CalcGapJacobian(Eigen::Map<const VectorXd>(y, run.n_), &W);
          g[3] = W.dot(Eigen::Map<const VectorXd>(y + run.n_, run.n_));
        }
      }
      return 0;
    } catch (const std::exception& e) {
      run.model_error_ = e.what();
      return -1;
    }
  }

  MechanicalSample Sample(double t, const double* y) const {
    MechanicalSample s;
    s.t = t;
    s.j_r = j_r_;
    s.j_x = j_x_;
    VectorXd ra;
    Reference(t, y, &s.r_q, &s.r_v, &ra);
    s.x_q = Plant(y, 0);
    s.x_v = Plant(y, n_);
    Flow(t, y, &s.u, &s.lambda);
    s.gap = p_.model->CalcGap(s.x_q);
    s.contact = contact_;
    s.mode = implementation().sampled() ? held_mode_ : mode_;
    s.lyapunov = p_.law->Lyapunov(*p_.model, t, s.r_q, s.r_v, s.x_q, s.x_v, s.mode);
    if (contact_) {
      Eigen::RowVectorXd W;
      p_.model->CalcGapJacobian(s.x_q, &W);
      out_->contact_gap_drift = std::max(out_->contact_gap_drift, std::fabs(s.gap));
      out_->contact_velocity_drift = std::max(out_->contact_velocity_drift, std::fabs(W.dot(s.x_v)));
    }
    return s;
  }

  void Event(double t, EventKind kind, EventCopy copy, double value) {
    MechanicalEvent e;
    e.t = t;
    e.kind = kind;
    e.copy = copy;
    e.j_r = j_r_;
    e.j_x = j_x_;
    e.value = value;
    out_->events.push_back(e);
    if (observer_ != nullptr) observer_->OnEvent(e);
  }

  // A row: to the observer when there is one, else into the result.
  void Push(MechanicalSample s) {
    // Theorem 2's V along the run: its largest rise between rows of the flow and across the
    // rows of one time (a jump or a switch), relative to V(t0): the solver's noise in V is
    // absolute (about |e|·atol), so a rise relative to a V that has converged to 1e-20 says
    // nothing.
    if (std::isnan(first_v_)) first_v_ = s.lyapunov;
    if (!std::isnan(s.lyapunov) && !std::isnan(last_v_)) {
      const double rise = (s.lyapunov - last_v_) / std::max(first_v_, std::numeric_limits<double>::min());
      double& worst = s.t == last_v_t_ ? out_->lyapunov_rise_jump : out_->lyapunov_rise_flow;
      worst = std::isnan(worst) ? rise : std::max(worst, rise);
    }
    last_v_ = s.lyapunov;
    last_v_t_ = s.t;
    if (observer_ != nullptr) {
      observer_->OnSample(s);
    } else {
      out_->samples.push_back(std::move(s));
    }
  }

  // Whether a copy leaving an impact with normal velocity γ⁺ and normal acceleration a_N
  // accumulates: the next flight would rise less than zeno_height (the 1-DOF rule, in the
  // normal direction).
  bool Accumulates(double gamma_post, double normal_acceleration) const {
    return normal_acceleration < 0.0 && gamma_post * gamma_post / (2.0 * -normal_acceleration) < o_.zeno_height;
  }

  // The impact of the plant at (t, y) (γ < 0), then, when its impacts accumulate, persistent contact.
  void PlantImpact(double t, double* y) {
    const VectorXd q = Plant(y, 0);
    Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
    const ImpactOutcome out = ApplyImpactLaw(*p_.model, q, v, p_.model->restitution());
    v = out.v_post;
    ++j_x_;
    history_.AddPlantImpact(t);
    Event(t, EventKind::kImpact, EventCopy::kPlant, out.normal_velocity_pre);
    if (Accumulates(out.normal_velocity_post, NormalAcceleration(t, y))) EnterContact(t, y, out.normal_velocity_post);
  }

  // λ fell to zero: the plant leaves the constraint. The contact phase's drift may leave a
  // slightly inward normal velocity; it is removed (along M⁻¹Wᵀ), so that the plant does not
  // graze the constraint again within rounding of the lift-off.
  void LiftOff(double t, double* y) {
    contact_ = false;
    const VectorXd q = Plant(y, 0);
    Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
    Eigen::RowVectorXd W;
    p_.model->CalcGapJacobian(q, &W);
    if (W.dot(v) < 0.0) v = ApplyImpactLaw(*p_.model, q, v, 0.0).v_post;
    Event(t, EventKind::kLiftOff, EventCopy::kPlant, 0.0);
  }

  // Persistent contact: the normal velocity removed along M⁻¹Wᵀ (a plastic impact), if the
  // contact force then presses (λ ≥ 0).
  void EnterContact(double t, double* y, double gamma) {
    const VectorXd q = Plant(y, 0);
    Eigen::Map<VectorXd> v(y + plant_offset() + n_, n_);
    v = ApplyImpactLaw(*p_.model, q, v, 0.0).v_post;
    contact_ = true;
    double lambda = 0.0;
    Flow(t, y, nullptr, &lambda);
    if (lambda < 0.0) {
      contact_ = false;  // it would pull: the plant leaves at once
      return;
    }
    Event(t, EventKind::kStick, EventCopy::kPlant, gamma);
  }

  const MechanicalProblem& p_;
  const SimulatorOptions& o_;
  MechanicalResult* out_;
  MechanicalObserver* const observer_;
  const int n_;
  const bool integrated_;
  const bool affine_;
  bool exact_segment_ = false;  // the segment's integrator decides the roots' signs (affine, not sliding)
  bool contact_ = false;
  long j_r_ = 0;
  long flight_ = 0;  // the closed form's flight the time basis describes (affine)
  Eigen::MatrixXd basis_q_, basis_v_, basis_a_;  // (q, v, q̈) = these · z (affine)
  int j_x_ = 0;
  std::string model_error_;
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
  int held_mode_ = 0;
  std::vector<double> switch_times_;
  std::vector<int> switch_sign_;  // σ_i: the sign of s_i where the current segment began
  std::string stop_reason_;       // why a switched law's run stops (solver.switching = stop)
  double first_v_ = std::numeric_limits<double>::quiet_NaN();
  double last_v_ = std::numeric_limits<double>::quiet_NaN();
  double last_v_t_ = 0.0;
};

// After a root return at *t_new: a minimum of a gap (found[2] the plant's, or of λ in contact;
// found[3] the integrated reference's) that lies below zero means the function crossed zero and
// came back within the step. Its first crossing after t_step (the step's start, where the gap was
// positive) is located by bisection on the dense output, to rounding, and becomes the event:
// the state there, found[1] (plant) or found[0] (reference) set. A minimum above the
// constraint is no event.
void ResolveMissedCrossing(const Run& run, const SegmentIntegrator& integrator, double t_step, double* t_new,
                           std::vector<double>* y_new, int* found) {
  // The plant's watched function: its gap, or λ in contact (at time t: λ depends on the law).
  double t_eval = *t_new;
  auto gap = [&](const double* y, bool reference) {
    if (reference) return run.p_.model->CalcGap(Eigen::Map<const VectorXd>(y, run.n_));
    if (!run.contact_) return run.p_.model->CalcGap(run.Plant(y, 0));
    double lambda = 0.0;
    run.Flow(t_eval, y, nullptr, &lambda);
    return lambda;
  };
  const bool plant_dip = found[2] != 0 && gap(y_new->data(), false) < 0.0;
  const bool reference_dip = found[3] != 0 && run.integrated_ && gap(y_new->data(), true) < 0.0;
  found[2] = found[3] = 0;
  if (!plant_dip && !reference_dip) return;
  std::vector<double> y(y_new->size());
  double best = *t_new;
  int slot = 0;
  for (const bool reference : {false, true}) {
    if (!(reference ? reference_dip : plant_dip)) continue;
    double lo = t_step, hi = *t_new;
    for (int k = 0; k < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(hi)); ++k) {
      const double mid = 0.5 * (lo + hi);
      if (!integrator.Dense(mid, y.data())) break;
      t_eval = mid;
      (gap(y.data(), reference) > 0.0 ? lo : hi) = mid;
    }
    if (hi < best) {
      best = hi;
      slot = reference ? 0 : 1;
    }
  }
  if (!integrator.Dense(best, y.data())) return;
  *t_new = best;
  *y_new = y;
  found[slot] = -1;
}

// After a root return at *t_new: a minimum of σ_i s_i (found[6 + k + i]) that lies below zero
// means s_i crossed its surface and came back within the step. Its first crossing after t_step
// is located by bisection on the dense output, to rounding, and becomes a switching root there
// (found[4 + i] = −σ_i, the side it crossed to). A minimum on its own side is no event.
void ResolveMissedSwitch(const Run& run, const SegmentIntegrator& integrator, double t_step, double* t_new,
                         std::vector<double>* y_new, int* found) {
  const int k = run.num_switching_;
  if (k == 0 || run.switch_sign_.empty()) return;
  auto value = [&](double t, const double* y, int i) {
    return run.switch_sign_[static_cast<std::size_t>(i)] * run.SwitchingValues(t, y)[static_cast<std::size_t>(i)];
  };
  std::vector<double> y(y_new->size());
  double best = *t_new;
  int slot = -1;
  for (int i = 0; i < k; ++i) {
    if (found[6 + k + i] == 0) continue;
    found[6 + k + i] = 0;
    if (found[4 + i] != 0 || value(*t_new, y_new->data(), i) >= 0.0) continue;  // reported, or no dip
    double lo = t_step, hi = *t_new;
    for (int n = 0; n < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(hi)); ++n) {
      const double mid = 0.5 * (lo + hi);
      if (!integrator.Dense(mid, y.data())) break;
      (value(mid, y.data(), i) > 0.0 ? lo : hi) = mid;
    }
    if (hi < best || slot < 0) {
      best = hi;
      slot = i;
    }
  }
  if (slot < 0 || !integrator.Dense(best, y.data())) return;
  if (best < *t_new) {  // an earlier event than the step's: what was found at its end comes later
    for (std::size_t j = 0; j < 4 + static_cast<std::size_t>(k) + 2; ++j) found[j] = 0;
  }
  *t_new = best;
  *y_new = y;
  found[4 + slot] = -run.switch_sign_[static_cast<std::size_t>(slot)];
}

}  // namespace

MechanicalSimulator::MechanicalSimulator(const SimulatorOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
}

MechanicalResult MechanicalSimulator::Simulate(const MechanicalProblem& p, MechanicalObserver* observer) const {
  std::string error;
  if (!p.IsValid(&error)) throw std::invalid_argument(error);
  if (options_.method == IntegrationMethod::kAffine) {
    const int n = p.model->num_dofs();
    const int states = (p.reference_source == ReferenceSource::kIntegrated ? 4 : 2) * n + kBasis;
    std::string why;
    if (!p.model->IsAffine()) why = "an affine model (linear); " + p.model->Describe() + " is not";
    else if (!p.law->IsAffine()) why = "a law affine in the state; '" + p.law->Name() + "' is not declared affine";
    else if (states > 16) {
      why = "at most 16 states: " + std::to_string(states) + " here (" + std::to_string(n) +
            " DOF, the time basis of 6" + (p.reference_source == ReferenceSource::kIntegrated ? ", the integrated reference" : "") + ")";
    }
    if (!why.empty()) throw std::invalid_argument("SimulatorOptions::method = affine. Violated constraint: " + why + " (use adams or bdf).");
  }
  const auto start = std::chrono::steady_clock::now();
  MechanicalResult out;
  Run run(p, options_, &out, observer);
  const int n = p.model->num_dofs();
  std::vector<double> y(static_cast<std::size_t>(run.size()));
  double t = p.t0;
  if (run.integrated_) {
    VectorXd rq, rv;
    p.reference->Evaluate(p.t0, &rq, &rv);
    Eigen::Map<VectorXd>(y.data(), n) = rq;
    Eigen::Map<VectorXd>(y.data() + n, n) = rv;
  }
  Eigen::Map<VectorXd>(y.data() + run.plant_offset(), n) = p.q0;
  Eigen::Map<VectorXd>(y.data() + run.plant_offset() + n, n) = p.v0;
  run.SetBasis(t, y.data());
  auto finish = [&](SimulationStatus status, std::string message) {
    if (t > p.t0) out.saturated_fraction = run.input_.SaturatedTime(t) / (t - p.t0);
    out.status = status;
    out.message = std::move(message);
    out.end_time = t;
    out.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  try {
    // A sampled law reads its first sample at t0 (with d = 0 it acts at once), before the rest
    // check and the first row. A plant that starts resting on the constraint starts in contact.
    run.StartMode(t, y.data());
    run.ServeSampleAt(t, y.data());
    // A plant that starts on the constraint moving into it is in the jump set: it jumps at t0
    // (the integrator could not see the crossing, the gap being zero where it starts).
    bool starts_with_impact = false;
    {
      Eigen::RowVectorXd W;
      p.model->CalcGapJacobian(p.q0, &W);
      if (std::fabs(p.model->CalcGap(p.q0)) <= 1e-12 && W.dot(p.v0) < 0.0) {
        starts_with_impact = true;
      } else if (std::fabs(p.model->CalcGap(p.q0)) <= 1e-12 && W.dot(p.v0) <= 0.0) {
        if (run.Accumulates(W.dot(p.v0), run.NormalAcceleration(t, y.data()))) run.EnterContact(t, y.data(), W.dot(p.v0));
      }
    }
    run.Push(run.Sample(t, y.data()));
    if (starts_with_impact) {
      run.PlantImpact(t, y.data());
      run.SelectMode(t, y.data());
      run.Push(run.Sample(t, y.data()));
    }
  } catch (const std::exception& e) {
    return finish(SimulationStatus::kModelFailure, e.what());
  }
  SegmentSystem system;
  system.size = run.size();
  system.rhs = &Run::Rhs;
  system.roots = &Run::Roots;
  system.data = &run;
  system.root_directions = {-1, -1, +1, +1};  // gaps closing; λ falling to zero (lift-off); gaps' minima
  system.root_directions.resize(static_cast<std::size_t>(4 + run.num_switching_), 0);  // a law's switching functions
  if (run.num_switching_ > 0) {
    system.root_directions.insert(system.root_directions.end(), {-1, -1});  // a sliding motion's exits
    system.root_directions.resize(system.root_directions.size() + static_cast<std::size_t>(run.num_switching_), +1);  // minima of σ s
  }
  std::unique_ptr<SegmentIntegrator> integrator_owner;
  if (options_.method == IntegrationMethod::kAffine) {
    integrator_owner = std::make_unique<WideAffineFlowIntegrator>(system, options_);
  } else {
    integrator_owner = std::make_unique<CvodeIntegrator>(system, options_, t, y.data(), p.t_end);
  }
  // Sliding motions follow Filippov's field, which is not affine: under method affine they are
  // integrated by CVODE Adams with the run's tolerances (as 1-DOF).
  std::unique_ptr<SegmentIntegrator> sliding_owner;
  SegmentIntegrator* integrator = integrator_owner.get();
  auto add_stats = [&] {
    integrator_owner->AddStatistics(&out.stats);
    if (sliding_owner) sliding_owner->AddStatistics(&out.stats);
  };
  const double dt = options_.output_dt;
  long grid = 1;  // the next grid row is t0 + grid · dt
  long steps = 0;
  std::vector<double> y_new(y.size()), dense(y.size());
  // A segment ends at a root (an impact, a lift-off), the closed-form reference's next impact,
  // a sample or a delayed update, or t_end.
  auto stop_time = [&] {
    double stop = std::min(p.t_end, run.input_.NextStopTime());
    if (!run.integrated_) stop = std::min(stop, p.reference->ImpactTime(run.j_r_));
    if (run.affine_) stop = std::min(stop, run.FlightEnd());
    if (run.uses_history_ && !p.implementation.sampled()) {
      stop = std::min(stop, p.law->NextHistoryTime(t, run.history_));  // a detection, a window's end
    }
    return stop;
  };
  while (t < p.t_end) {
    int flag = kStepTaken;
    std::vector<int> found_slots(system.root_directions.size(), 0);
    int* found = found_slots.data();
    double t_new = t;
    const double stop = stop_time();
    if (stop - t <= Coincidence(t)) {
      // A stop that rounding puts just after t (k·h + d next to the reference's impact time):
      // the same time, processed without a step.
      t = std::max(t, stop);
      flag = kStepStop;
    } else {
      run.SetBasis(t, y.data());
      integrator = integrator_owner.get();
      run.exact_segment_ = run.affine_;
      if (run.sliding_.active() && run.affine_) {
        if (!sliding_owner) {
          SimulatorOptions adams = options_;
          adams.method = IntegrationMethod::kAdams;
          sliding_owner = std::make_unique<CvodeIntegrator>(system, adams, t, y.data(), p.t_end);
        }
        integrator = sliding_owner.get();
        run.exact_segment_ = false;
      }
      run.SetSwitchSigns(t, y.data());
      integrator->Restart(t, y.data(), stop);
      out.stats.restarts += 1;
    }
    try {
      while (flag == kStepTaken) {
        if (++steps > options_.max_steps) {
          add_stats();
          return finish(SimulationStatus::kSolverFailure, "CV_TOO_MUCH_WORK: more than solver.max_steps = " +
                                                               std::to_string(options_.max_steps) + " steps");
        }
        flag = integrator->Step(&t_new, y_new.data());
        if (flag < 0) {
          add_stats();
          if (!run.model_error_.empty()) return finish(SimulationStatus::kModelFailure, run.model_error_);
          return finish(SimulationStatus::kSolverFailure, integrator->LastError() + " at t = " + FormatShortest(t));
        }
        if (!run.model_error_.empty()) {
          // SUNDIALS' fixed-point iteration treats a failing right-hand side as recoverable and
          // would creep towards the failure with ever smaller steps: a model that threw or gave
          // NaN ends the run at the last step it accepted.
          add_stats();
          t = t_new;
          y = y_new;
          run.Push(run.Sample(t, y.data()));
          return finish(SimulationStatus::kModelFailure, run.model_error_);
        }
        if (flag == kStepRoot) {
          integrator->RootsFound(found);
          ResolveMissedCrossing(run, *integrator, t, &t_new, &y_new, found);
          ResolveMissedSwitch(run, *integrator, t, &t_new, &y_new, found);
        }
        for (; dt > 0.0 && p.t0 + grid * dt < t_new; ++grid) {
          const double tg = p.t0 + grid * dt;
          if (integrator->Dense(tg, dense.data())) run.Push(run.Sample(tg, dense.data()));
        }
        if (!p.implementation.sampled()) run.TrackRequestedInput(t_new, y_new.data());
        t = t_new;
        y = y_new;
        if (observer != nullptr && !observer->KeepGoing(t)) {
          add_stats();
          run.Push(run.Sample(t, y.data()));
          return finish(SimulationStatus::kInterrupted, "interrupted at t = " + FormatShortest(t));
        }
      }
    } catch (const std::exception& e) {
      add_stats();
      return finish(SimulationStatus::kModelFailure, e.what());
    }
    try {
      // What happened at t: the closed-form reference's impact, due at the stop time (also when
      // a root fell on it), and the roots; rows before and after them.
      const bool reference_due =
          !run.integrated_ && t < p.t_end && t >= p.reference->ImpactTime(run.j_r_) - Coincidence(t);
      const bool jumps = reference_due || found[0] != 0 || found[1] != 0;
      if (jumps || t >= p.t_end) run.Push(run.Sample(t, y.data()));
      if (reference_due) {
        ++run.j_r_;
        run.history_.reference_jumps = static_cast<int>(run.j_r_);
        run.Event(t, EventKind::kImpact, EventCopy::kReference, 0.0);
      }
      if (run.affine_ && t >= run.FlightEnd() - Coincidence(t)) {  // a new flight: its basis
        ++run.flight_;
        run.SetBasis(t, y.data());
      }
      if (found[0] != 0) {  // the integrated reference reaches the constraint
        const VectorXd rq = Eigen::Map<const VectorXd>(y.data(), n);
        Eigen::Map<VectorXd> rv(y.data() + n, n);
        const ImpactOutcome impact = ApplyImpactLaw(*p.model, rq, rv, p.model->restitution());
        rv = impact.v_post;
        ++run.j_r_;
        run.history_.reference_jumps = static_cast<int>(run.j_r_);
        run.Event(t, EventKind::kImpact, EventCopy::kReference, impact.normal_velocity_pre);
        Eigen::RowVectorXd W;
        p.model->CalcGapJacobian(rq, &W);
        const VectorXd a = Acceleration(*p.model, t, rq, rv, p.reference->Feedforward(t), false);
        if (run.Accumulates(impact.normal_velocity_post, W.dot(a) + p.model->CalcGapBias(rq, rv))) {
          run.Push(run.Sample(t, y.data()));
          add_stats();
          return finish(SimulationStatus::kReferenceViolatesAssumption1,
                        "the reference's impacts accumulate at t = " + FormatShortest(t) + " (its phase drifted from the closed form; use the closed form)");
        }
      }
      if (found[1] != 0) {
        if (run.contact_) {
          run.LiftOff(t, y.data());
        } else {
          // An impact, unless the normal velocity is at rounding level: a grazing touch (just
          // after a lift-off, the contact's drift) changes v by (1 + ε)γ, nothing.
          Eigen::RowVectorXd W;
          p.model->CalcGapJacobian(run.Plant(y.data(), 0), &W);
          const VectorXd v = run.Plant(y.data(), n);
          if (W.dot(v) < -1e-12 * (1.0 + v.norm())) run.PlantImpact(t, y.data());
        }
      }
      bool switching_root = false;
      for (int i = 0; i < run.num_switching_ + (run.num_switching_ > 0 ? 2 : 0); ++i) {
        switching_root = switching_root || found[4 + i] != 0;
      }
      if ((jumps || switching_root) && t < p.t_end) {
        const bool settled = jumps ? run.SelectMode(t, y.data()) : run.HandleSwitching(t, y.data(), found);
        if (switching_root && !jumps) run.Push(run.Sample(t, y.data()));
        if (!settled) {
          run.Push(run.Sample(t, y.data()));
          add_stats();
          if (!run.stop_reason_.empty()) return finish(SimulationStatus::kChattering, "law '" + p.law->Name() + "': " + run.stop_reason_);
          return finish(SimulationStatus::kChattering,
                        "law '" + p.law->Name() + "': more than solver.chattering_switches = " +
                            std::to_string(options_.chattering_switches) + " mode switches within " +
                            FormatShortest(options_.chattering_window) + " s at t = " + FormatShortest(t) +
                            " (the switches accumulate: solver.chattering_switches, chattering_window)");
        }
      }
      if (jumps && t < p.t_end) run.Push(run.Sample(t, y.data()));
      if (t < p.t_end) run.ServeSampleAt(t, y.data());
      if (run.uses_history_ && !p.implementation.sampled() && t < p.t_end) {
        run.SetMode(t, p.law->HistoryMode(t, run.history_));  // a detection, a window's end
      }
    } catch (const std::exception& e) {
      add_stats();
      return finish(SimulationStatus::kModelFailure, e.what());
    }
    if (static_cast<long>(out.events.size()) > options_.max_events) {
      add_stats();
      return finish(SimulationStatus::kEventLimit, "more than solver.max_events = " + std::to_string(options_.max_events) + " events");
    }
  }
  add_stats();
  return finish(SimulationStatus::kReachedEnd, "");
}

}  // namespace hytrack
