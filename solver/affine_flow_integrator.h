#pragma once

/// @file
/// SegmentIntegrator for a right-hand side that is affine and time-invariant on each segment,
/// ẏ = A y + b: the exact flow, evaluated as its Taylor series to rounding error.
///
/// Between events the paper's closed loops are of this kind: under a constant, spring or damper
/// force and a piecewise-constant feedforward, the plant in a frozen mode of PD, [11] or (12)
/// and the reference copy of (6a) are linear in (r, x) plus a constant. For such a segment the
/// solution is a convergent power series in t − t0 whose coefficients are c_0 = y0,
/// c_1 = A y0 + b, c_{k+1} = A c_k / (k + 1); summed for |t − t0| ≤ 1/(2‖A‖∞) it is exact to a
/// few ulp, and it is also the dense output. Roots of g(t, y(t)) are bracketed by sampling the
/// series within each step and located by safeguarded secant (Illinois) iteration on the same
/// series, so event times are exact to rounding instead of to the tolerance of a multistep
/// method, and nothing restarts at order 1 after an event (the cost CvodeIntegrator pays at
/// every one of the run's restarts).
///
/// A and b are found at a restart from n + 1 evaluations of F, and two more evaluations check
/// that F is affine in y and does not depend on t; a right-hand side that fails the check ends
/// the run with a solver failure naming the component, so a wrong IsAffine() declaration cannot
/// pass silently. A restart whose segment key (SetSegmentKey) was seen before takes A, b and the
/// root models from that restart instead, checked by F and g at the new state (a failed check
/// linearises and fits anew). rtol, atol and min_step do not apply; max_step bounds the step. A
/// step that ends at the stop time also samples the stop window past it (SetStopWindow).
///
/// **Sliding segments.** Given the two sides' fields and the surface (SegmentSystem::side_rhs,
/// surface), the integrator carries Filippov's field F = F₋ + α (F₊ − F₋) instead: F± are fitted
/// as affine and s as quadratic at the restart, the assembled field is checked against rhs, and
/// each step's series comes from the recursion for α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋) order by order
/// (affine_sliding_flow.cc). Everything below then works on that series unchanged. A field that
/// fails the checks makes Ready() false (the hybrid loop then uses CVODE for the segment).
///
/// **Root functions: the guarantee.** At each restart every root function g is fitted by a
/// quadratic model in the state, g(y0 + d) = g0 + ∇gᵀd + ½dᵀHd, from 1 + 2n + n(n−1)/2
/// evaluations, and the fit is verified at a further state and a later time. On a step the state
/// is the series y(τ) = Σ c_k τ^k, so such a g is the polynomial g(y(τ)) with coefficients from
/// the series (a Cauchy product; its pairs below a few ulp of the whole are dropped and their
/// bound joins the margin). Each step is split until, on every piece, each such g is
/// either of one certified sign or certified monotone (CertifiedSign on g and on ġ, from Taylor
/// coefficients with a bound on the rest); the pieces' ends are sample points. Every sign change
/// of such a g within the step is therefore seen, with at most one root per piece, and the
/// earliest is located — no crossing is stepped over, up to rounding: a tangency where g and ġ
/// both stay within the rounding bound for 2^-40 of a step is not split further (it is not a
/// crossing that can be decided in floating point). At a restart the models are reused when they
/// still reproduce g (ReuseRootModels), also across a slot that the event set holds constant
/// while unused and uses again later. The paper's root functions all qualify:
/// r1, x1 and lift-off are linear in the state, law (12)'s switching functions quadratic. Their
/// companions (SegmentSystem::companion_of) are then not needed and are ignored. A function that
/// fails the fit (a user's non-polynomial law) is sampled kSamples times per step together with
/// its companion, the same safeguard as CVODE's.

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// At most kMaxSize states: AffineFlowIntegrator (4, the extended system (6) of one DOF) and
/// WideAffineFlowIntegrator (16, n-DOF `linear` models with the reference's time basis).
template <int kMaxSize>
class BasicAffineFlowIntegrator final : public SegmentIntegrator {
 public:
  /// @throws std::invalid_argument when the system has more than kMaxSize states.
  BasicAffineFlowIntegrator(const SegmentSystem& system, const SimulatorOptions& options);

  void Restart(double t, const double* y, double stop_time) override;
  int Step(double* t, double* y) override;
  void RootsFound(int* found) const override;
  bool Dense(double t, double* y) const override;
  std::string LastError() const override { return error_; }
  bool Ignores(int i) const override { return ignored_[i] != 0; }
  void SetStopWindow(double window) override { stop_window_ = window; }
  void SetSegmentKey(const std::vector<double>& key) override { key_ = key; }
  void AddStatistics(SimulationStatistics* stats) const override;
  /// Whether the last Restart derived the segment's field; false: the next Step fails with
  /// LastError() (a caller with another integrator for the segment may use that instead).
  bool Ready() const override { return pending_flag_ == 0; }

 private:
  static constexpr int kMaxTerms = 48;
  static constexpr int kSamples = 16;      // root-function samples per step
  static constexpr int kEarlySamples = 3;  // extra samples early in a segment's first step

  int Field(int side, double t, const double* y, double* f);  // F (0) or a sliding side's F± (±1)
  int Linearize();                                // A, b at (t_, y_); a negative flag on failure
  int LinearizeField(int side, double (*a)[kMaxSize], double* b);  // the same for any Field
  int CheckAffine(int side, const double (*a)[kMaxSize], const double* b, double t, const double* y,
                  const double* f0, const double* scale, const char* what);
  int BoundStep();                                // h_max_ from A; a negative flag on failure
  void Expand(double h);                          // the series at t_ for a step of length h
  void Evaluate(double tau, double* y) const;     // the series at t_step_ + tau, kMaxSize entries
  int Roots(double t, const double* y, double* g);  // g, counted; the callback's flag
  // The three parts of a step; each returns 0 or a negative flag.
  int ActivateAhead(double h);  // inactive functions take their value just ahead
  int Sample(double h, double* lo, double* hi, double* y_hi, bool* crossed);  // bracket a root
  int SampleBeyondStop(double h, double* lo, double* hi, double* y_hi, bool* crossed);
  int Refine(double* lo, double* hi, double* y_hi);  // shrink the bracket to a few ulp
  bool Reportable(int i, double before, double after) const;
  // The rigorous part (see the file comment).
  struct RootModel;
  int FitRootModels();            // at a restart; a negative flag on failure
  // The fit's probes of the m root functions (surface: of the sliding surface) around `center`
  // with sizes `scale`, into fit_plus_, fit_minus_, fit_both_ and fit_check_ (the verification
  // state center + d at a later time); then one function's model from them.
  int ProbeModels(bool surface, int m, const double* center, const double* scale, double* d);
  void FitModel(int k, int m, double g0, const double* scale, const double* d, RootModel* model) const;
  bool ReuseRootModels();         // the previous models still hold: moved to the new centre
  void Stash(int k);              // keeps slot k's model (with its centre) for its next use
  void Displacement(double h);    // e_ and reach_ of the current step
  bool Excluded(int i) const;     // g keeps its sign on the step, by a bound on the model
  void PolynomialOf(int i, double* p, int* degree, double* margin) const;
  void SignPoints(double h);      // the pieces' ends of every fitted function into points_
  void Activate(const double* g);                  // CVODE's rule for roots that start at zero
  // What a restart derived for a segment key (SetSegmentKey), used again at the next restart
  // with an equal key instead of the n + 3 evaluations of Linearize and the probe of
  // ReuseRootModels; each is checked at the new state first.
  struct SegmentMemo;
  SegmentMemo* FindMemo();
  bool FieldFromMemo(const SegmentMemo& memo);   // A, b, checked by F at y0; false: Linearize
  bool ModelsFromMemo(const SegmentMemo& memo);  // moved to y0, checked by g(y0); false: fit
  void Remember(SegmentMemo* memo);
  // A sliding segment (system_.side_rhs set; affine_sliding_flow.cc): Filippov's field from
  // the two sides' affine fields and the surface's quadratic model, and its Taylor series by the
  // recursion for the ratio α = N/D, order by order.
  int FitSlidingField();                                  // at a restart; a negative flag on failure
  void SlidingField(const double* y, double* f) const;   // the model's F at y
  double ExpandSliding(double h);  // the series at t_ for a step of at most h; the step it allows
  // The lanes the root models' loops run over: all four for the 1-DOF system (a constant the
  // compiler unrolls), n for the wide one. Lanes past n are zero in e_, grad and hessian.
  int Lanes() const { return kMaxSize == 4 ? 4 : n_; }
  // The n_ states out to a caller's array (a fixed-size copy for the common n_ = kMaxSize).
  void CopyState(const double* from, double* to) const {
    if (n_ == kMaxSize) {
      std::copy(from, from + kMaxSize, to);
    } else {
      std::copy(from, from + n_, to);
    }
  }

  const SegmentSystem system_;
  const SimulatorOptions options_;
  const int n_;
  const int num_roots_;

  double a_[kMaxSize][kMaxSize] = {};
  double b_[kMaxSize] = {};
  const bool sliding_;  // the system has side_rhs and surface: every segment slides

  double h_max_ = 0.0;
  double t_ = 0.0;
  double stop_time_ = 0.0;
  double stop_window_ = 0.0;  // SetStopWindow
  double y_[kMaxSize] = {};
  int pending_flag_ = 0;  // a failure found by Restart, returned by the next Step
  bool fresh_ = true;     // no step since the last restart or root

  // The current step's series (valid on [t_step_, t_step_ + h_step_]).
  double t_step_ = 0.0;
  double h_step_ = 0.0;
  int num_terms_ = 1;
  double coefficients_[kMaxTerms][kMaxSize] = {};

  // A root function's quadratic model around the restart state y0_ (see the file comment).
  struct RootModel {
    bool fitted = false;  // the quadratic fit held
    bool linear = true;   // H = 0
    bool constant = false;  // ∇g = 0 and H = 0: cannot cross (e.g. a masked slot)
    double g0 = 0.0;
    double grad[kMaxSize] = {};
    double hessian[kMaxSize][kMaxSize] = {};
    double hessian_norm = 0.0;  // ‖H‖∞, the largest row sum of |H|
    double scale = 0.0;         // the largest |g| at the fit's probes
    double fit_error = 0.0;     // its error at the verification probe
    // g at the centre + d.
    double At(const double* d, int n) const {
      double value = g0;
      for (int a = 0; a < n; ++a) {
        value += grad[a] * d[a];
        if (!linear) {
          for (int b = 0; b < n; ++b) value += 0.5 * d[a] * hessian[a][b] * d[b];
        }
      }
      return value;
    }
    // ∇g moved to the centre + d (H is unchanged; g0 is the caller's).
    void MoveGradient(const double* d, int n) {
      if (linear) return;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) grad[a] += hessian[a][b] * d[b];
      }
    }
  };
  // While sliding: F₊ = a_plus y + b_plus, F₋ = a_ y + b_ (so that the rest of the class sees
  // the negative side's field), s's quadratic model around `center`, and k.
  struct SlidingModel {
    double a_plus[kMaxSize][kMaxSize] = {};
    double b_plus[kMaxSize] = {};
    RootModel surface;
    double center[kMaxSize] = {};
    double stabilization = 0.0;
  } sliding_model_;
  std::vector<RootModel> models_;
  std::vector<RootModel> stashed_;  // per slot: the function's model while the slot is unused
  std::vector<std::array<double, kMaxSize>> stash_center_;
  std::vector<char> have_stash_;
  std::vector<char> reuse_change_;  // ReuseRootModels' scratch
  double y0_[kMaxSize] = {};
  double probe_scale_[kMaxSize] = {};
  bool all_fitted_ = false;      // no function needs the regular samples
  bool have_models_ = false;     // models_ hold a fit
  std::vector<char> ignored_;    // companions of fitted functions
  std::vector<int> live_;        // the other slots: the ones a step checks for crossings
  std::vector<double> points_;   // this step's sample points
  struct Piece {                 // SignPoints' pieces of a step still to decide
    double a, b;
    int depth;
  };
  std::vector<Piece> pieces_;
  double e_[kMaxTerms][kMaxSize] = {};  // the step's series of y(τ) − y0
  double reach_ = 0.0;                  // max_i |y_i(τ) − y0_i| / s_i over the step, a bound
  double delta_[kMaxSize] = {};         // Σ_{k≥1} |c_k,i| h^k: how far y_i moves in the step
  double step_ = 0.0;                   // h of the step SignPoints works on
  std::vector<double> fit_plus_, fit_minus_, fit_both_, fit_check_;  // FitRootModels' probes

  struct SegmentMemo {
    std::vector<double> key;
    double a[kMaxSize][kMaxSize] = {};
    double b[kMaxSize] = {};
    bool have_models = false;  // fitted models of every function (else only A, b are kept)
    std::vector<RootModel> models;
    std::vector<char> ignored;
    double center[kMaxSize] = {};
  };
  static constexpr int kMaxMemos = 16;  // then the oldest is replaced
  std::vector<double> key_;             // the next restart's key (SetSegmentKey); empty: none
  std::vector<SegmentMemo> memos_;
  int next_memo_ = 0;

  std::vector<double> g_lo_, g_hi_, g_mid_;
  std::vector<char> active_;
  std::vector<int> found_;
  std::string error_;

  long steps_ = 0;
  long rhs_evals_ = 0;
  long root_evals_ = 0;
  long sampled_steps_ = 0;  // steps where SignPoints ran out of pieces and sampled instead
};

using AffineFlowIntegrator = BasicAffineFlowIntegrator<4>;
using WideAffineFlowIntegrator = BasicAffineFlowIntegrator<16>;

}  // namespace hytrack
