#pragma once

/// @file
/// The root functions of a hybrid segment (RootLayout): impacts of both copies, lift-off, the
/// law's watched switching functions and a sliding motion's exits, each with its companion, the
/// rate that reveals its extrema. An extremum where a function has crossed zero since the
/// integrator's previous return is a root that a step-end sign check missed; CertifyExtremum
/// finds it.

#include <vector>

#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/segment_integrator.h"

namespace hytrack {

class SegmentEventSet {
 public:
  SegmentEventSet(const ClosedLoopModel& model, const SimulatorOptions& options);

  const RootLayout& layout() const { return layout_; }
  /// Fills system->root_directions and system->companion_of.
  void Describe(SegmentSystem* system) const;
  /// The integrator whose Ignores() tells which companions need not be computed.
  void set_integrator(const SegmentIntegrator* integrator) { integrator_ = integrator; }

  /// Freezes which root functions the current segment uses, from the model's phase and the
  /// integrator's Ignores(). Call it when a segment begins, before the integrator's Restart (so
  /// that a restart sees every companion) and again after it.
  void Freeze();
  /// Whether a primary is a root function of the current segment (the others are held at 1).
  bool Used(int slot) const { return used_[slot] != 0; }
  /// All root functions at (t, y): primaries and, with certify_roots, companions. 0, or −1 with
  /// the reason in the model's error().
  int Evaluate(double t, const double* y, double* g);
  /// After a root return at t that flagged `found`: if only companions (or nothing) fired and a
  /// primary has crossed zero since `since`, locates the earliest such root on the integrator's
  /// dense output, rewrites `found` to flag it, writes its state into y and its time into
  /// *t_root, and returns true.
  bool CertifyExtremum(const SegmentIntegrator& integrator, double since, double t, double* y,
                       std::vector<int>* found, double* t_root);

 private:
  void Primaries(double t, const double* y, double* g) const;
  bool ComputeUsed(int slot) const;
  // A used primary whose companion the integrator does not ignore.
  bool CompanionWanted(int slot) const { return wanted_[slot] != 0; }
  double Primary(int slot, double t, const double* y) const;
  double FiniteDifferenceRate(int slot, double t, const double* y, const double* dy) const;

  const ClosedLoopModel& model_;
  const bool certify_;
  const RootLayout layout_;
  const SegmentIntegrator* integrator_ = nullptr;
  mutable std::vector<double> scratch_;
  std::vector<double> g_, g_before_, rates_, s_dot_;
  std::vector<char> used_, wanted_;  // per primary, frozen by Freeze()
  bool any_wanted_ = false;          // some companion is computed
  bool field_wanted_ = false;        // some companion needs the segment's field
};

}  // namespace hytrack
