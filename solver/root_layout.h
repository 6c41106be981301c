#pragma once

/// @file
/// The event set of a hybrid segment: which root function sits in which slot, in which direction
/// it fires, and the companion that certifies it.
///
/// Primary root functions end a segment when they cross zero. Every primary g has a companion,
/// its rate ġ along the segment's field, in the slot primary + NumPrimaries(): a root of the
/// companion is an extremum of g. A step-end sign check misses a root of g only when g crosses
/// zero twice inside one step; between the two crossings lies an extremum, which the companion
/// reports. There the simulator checks the sign of g and, if g has crossed, locates the root it
/// missed (MissedRootSearch). Unused slots are held at the constant 1 (never a root).

namespace hytrack {

class RootLayout {
 public:
  static constexpr int kReference = 0;  ///< g_N(r_q), decreasing: impact of the reference (6b)
  static constexpr int kPlant = 1;      ///< g_N(q), decreasing: impact of the plant (6c)
  static constexpr int kLiftOff = 2;    ///< λ in persistent contact, decreasing: lift-off
  static constexpr int kFirstSwitch = 3;  ///< s_i of the law, either direction

  explicit RootLayout(int num_switching) : num_switching_(num_switching) {}

  int NumSwitching() const { return num_switching_; }
  /// Slot of s_i.
  int Switch(int i) const { return kFirstSwitch + i; }
  /// While sliding on s_i = 0: −ṡ₊ (the positive side's field turns away at its root: α = 1)
  /// and ṡ₋ (the negative side's field turns away: α = 0), both decreasing.
  int ExitPositive() const { return kFirstSwitch + num_switching_; }
  int ExitNegative() const { return kFirstSwitch + num_switching_ + 1; }
  int NumPrimaries() const { return kFirstSwitch + num_switching_ + 2; }
  int Companion(int primary) const { return primary + NumPrimaries(); }
  int Size() const { return 2 * NumPrimaries(); }

  /// Direction of a primary: −1 decreasing, +1 increasing, 0 both (CVodeSetRootDirection).
  int Direction(int primary) const {
    if (primary < kFirstSwitch || primary >= ExitPositive()) return -1;
    return 0;
  }
  /// A missed crossing in direction d has between its two roots an extremum where ġ crosses in
  /// direction −d (a minimum of a function that crosses downwards, …). A switching function
  /// crosses either way, but within a segment it has one sign σ, so only an extremum of σs that
  /// is a minimum matters: its companion is σṡ (SegmentEventSet), increasing.
  int CompanionDirection(int primary) const {
    const int d = Direction(primary);
    return d == 0 ? +1 : -d;
  }

 private:
  int num_switching_;
};

}  // namespace hytrack
