#pragma once

/// @file
/// The recorded hybrid arc of the extended system (6): samples on the hybrid time domain and the
/// event log, for a model of any n. The paper's x1, x2 are q1, v1 (and r1, r2 are r_q1, r_v1).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hytrack {

/// Why a row of the arc was recorded.
enum class SampleKind {
  kGrid,      ///< on the user's uniform grid, from CVODE's dense output
  kPreJump,   ///< (t, j) just before a jump
  kPostJump,  ///< (t, j + 1) just after it
  kEnd,       ///< the last point reached
  kStart,     ///< the initial point, recorded as such when there is no output grid
};

/// The state of both copies of (6) at one time: the reference's (empty without one) and the
/// plant's. A run records thousands of them, so the four vectors are views of one block, held
/// inline for n ≤ 2 and allocated once otherwise: a state is sized when it is made,
/// ExtendedState(n, reference), and its vectors keep that size (assigning a vector of another
/// size to one is an error). Copies view their own storage.
class ExtendedState {
 public:
  ExtendedState() = default;
  /// r_q, r_v of n entries (none unless `reference`) and q, v of n entries, all zero.
  ExtendedState(int n, bool reference);
  ExtendedState(const ExtendedState& other);
  ExtendedState(ExtendedState&& other) noexcept;
  ExtendedState& operator=(const ExtendedState& other) {
    if (this != &other && r_q.size() == other.r_q.size() && q.size() == other.q.size()) {
      // The same sizes: the views stay, only the entries are copied (a row per step does this).
      const Eigen::Index size = 2 * r_q.size() + 2 * q.size();
      std::copy(other.data(), other.data() + size, data());
      return *this;
    }
    return Assign(other);
  }
  ExtendedState& operator=(ExtendedState&& other) noexcept;
  ~ExtendedState() = default;

  /// The reference's position and velocity (n each; empty when the run has no reference).
  Eigen::Map<Eigen::VectorXd> r_q{nullptr, 0}, r_v{nullptr, 0};
  /// The plant's position and velocity (n each): for the paper's plant x1 = q(0), x2 = v(0).
  Eigen::Map<Eigen::VectorXd> q{nullptr, 0}, v{nullptr, 0};

  bool has_reference() const { return r_q.size() > 0; }

 private:
  static constexpr Eigen::Index kInline = 8;  // 4 n entries for n ≤ 2

  ExtendedState& Assign(const ExtendedState& other);    // a copy of another size
  double* data() { return 2 * r_q.size() + 2 * q.size() > kInline ? heap_.data() : inline_; }
  const double* data() const { return 2 * r_q.size() + 2 * q.size() > kInline ? heap_.data() : inline_; }
  void Allocate(Eigen::Index size);                      // storage for `size` entries, zero
  void Bind(Eigen::Index n_reference, Eigen::Index n);  // points the views into the storage
  void Reset();                                          // empty, as a moved-from state is

  // r_q, r_v, q, v back to back: in inline_ when they fit, else in heap_.
  double inline_[kInline] = {};
  Eigen::VectorXd heap_;
};

/// One row of the hybrid arc at hybrid time (t, j_r, j_x): both copies' states and what the
/// closed loop does there.
struct ArcSample : ExtendedState {
  ArcSample() = default;
  /// A row for n coordinates and m inputs (the reference's entries only with `reference`).
  ArcSample(int n, int m, bool reference) : ExtendedState(n, reference), u(Eigen::VectorXd::Zero(m)) {}

  double t = 0.0;
  int j_r = 0;  ///< reference jumps so far
  int j_x = 0;  ///< plant jumps so far
  /// The input applied (one entry per input), after saturation.
  Eigen::VectorXd u;
  double lambda = 0.0;   ///< the contact force on the plant, nonzero only in persistent contact
  double gap = 0.0;      ///< g_N(q)
  bool contact = false;  ///< the plant is in persistent contact (the constrained phase of (2))
  int mode = 0;          ///< the law's mode (while sliding: the mode on the side s_i > 0)
  /// While sliding on a switching surface s_i = 0: the mode on the side s_i < 0 (the row's u is
  /// then Filippov's equivalent control between `mode` and this mode); −1 otherwise.
  int sliding_mode = -1;
  SampleKind kind = SampleKind::kGrid;

  bool sliding() const { return sliding_mode >= 0; }
};

/// What happened at a HybridEvent.
enum class EventKind {
  kImpact,      ///< jump (1b) of one or both copies
  kModeSwitch,  ///< the controller's mode changed at a switching root
  kBreakpoint,  ///< a time breakpoint of the force or feedforward
  kZeno,        ///< impacts of the plant accumulate (value: accumulation time t∞)
  kStick,       ///< the plant enters persistent contact (value: its start, t∞ after a zeno event)
  kLiftOff,     ///< the contact force fell to zero: the plant leaves the constraint
  kSlidingStart,  ///< a sliding motion on a switching surface begins (see HybridEvent::sliding)
  kSlidingEnd,    ///< it ends: a field turned away (α = 0 or 1), an impact, a breakpoint, …
};

/// Which copy of (6) an event concerns (kBoth: simultaneous impacts, (6b) and (6c) together).
enum class EventCopy { kNone, kReference, kPlant, kBoth };

/// Names as in summary.json and the Python event log, e.g. "impact", "plant", "pre_jump".
std::string ToString(EventKind kind);
std::string ToString(EventCopy copy);
std::string ToString(SampleKind kind);

/// A sliding motion's surface and Filippov's quantities at a kSlidingStart or kSlidingEnd event.
struct SlidingInfo {
  int function = -1;       ///< index i of the switching function s_i whose surface it is
  int mode_positive = 0;   ///< the law's mode on the side s_i > 0
  int mode_negative = 0;   ///< the law's mode on the side s_i < 0
  double rate_positive = 0.0;  ///< ṡ_i along the positive side's field
  double rate_negative = 0.0;  ///< ṡ_i along the negative side's field
  /// Filippov's weight of the positive side's field, α = ṡ₋/(ṡ₋ − ṡ₊) (NaN if ṡ₊ = ṡ₋).
  double alpha = 0.0;
  /// At kSlidingEnd: why it ended ("alpha = 1", "alpha = 0", "impact", "breakpoint",
  /// "partition", "end"); at kSlidingStart: "".
  std::string reason;
};

/// One entry of the event log.
struct HybridEvent {
  HybridEvent() = default;
  /// An entry whose states are sized for n coordinates (ExtendedState(n, reference)).
  HybridEvent(int n, bool reference) : pre(n, reference), post(n, reference) {}

  double t = 0.0;
  EventKind kind = EventKind::kImpact;
  EventCopy copy = EventCopy::kNone;
  ExtendedState pre;   ///< both copies before
  ExtendedState post;  ///< both copies after
  int mode_before = 0;
  int mode_after = 0;
  int j_r = 0;  ///< counters after the event
  int j_x = 0;
  /// Kind-specific: an impact's normal velocity γ⁻ = W v⁻ before it (the plant's for kPlant and
  /// kBoth, the reference's for kReference); the accumulation time t∞ (kZeno) and the start of
  /// contact (kStick); the time itself for kBreakpoint and kLiftOff; the index i of the
  /// switching function s_i whose sign changed (kModeSwitch; −1 for a switch the law's impact
  /// history makes, as reference spreading's detection) or whose surface it is (kSlidingStart,
  /// kSlidingEnd).
  double value = 0.0;
  SlidingInfo sliding;  ///< kSlidingStart and kSlidingEnd only
};

/// A time interval of persistent contact; end < 0 when the plant never lifted off.
struct StickingInterval {
  double start = 0.0;
  double end = -1.0;
  bool open() const { return end < 0.0; }
};

/// A sliding motion that ends within 1e-12 max(1, |t|) of its start is the rounding of a
/// switching function at its root, not a motion: where a partition change meets a sliding
/// motion (law (12) at the reference's apex, γ_r = 0), γ_r evaluated to ~1e-13 may enter and
/// leave the surface within a few hundred ulp. It stays in the event log; counts, times and
/// intervals leave it out.
inline double ShortestSlidingMotion(double t) { return 1e-12 * (std::abs(t) > 1.0 ? std::abs(t) : 1.0); }

/// A time interval of a sliding motion on the surface s_function = 0 between two modes; end < 0
/// when the run ended sliding.
struct SlidingInterval {
  double start = 0.0;
  double end = -1.0;
  int function = -1;
  int mode_positive = 0;
  int mode_negative = 0;
  SlidingInfo entry;  ///< Filippov's quantities at the start
  SlidingInfo exit;   ///< … and at the end, with its reason (default while open)
  bool open() const { return end < 0.0; }
};

/// The hybrid arc: rows in hybrid-time order (t non-decreasing, j_r and j_x stepping by one at
/// jumps) and the event log.
struct HybridArc {
  std::vector<ArcSample> samples;
  std::vector<HybridEvent> events;

  /// Times of the impacts of the reference (copy = kReference or kBoth).
  std::vector<double> ReferenceImpactTimes() const;
  /// Times of the impacts of the plant.
  std::vector<double> PlantImpactTimes() const;
  /// Contact intervals from the kStick / kLiftOff events; start is the accumulation time.
  std::vector<StickingInterval> StickingIntervals() const;
  /// Sliding intervals from the kSlidingStart / kSlidingEnd events; one shorter than
  /// ShortestSlidingMotion() is none (ShortestSlidingMotion()).
  std::vector<SlidingInterval> SlidingIntervals() const;
  /// Number of events of one kind.
  long Count(EventKind kind) const;
};

}  // namespace hytrack
