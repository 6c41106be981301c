#pragma once

/// @file
/// What the simulator tells a law about the impacts so far: the hybrid time's jump counters of
/// both copies, the plant's last impacts, and the extended references when the law asked for
/// them. Reference spreading (ReferenceSpreadingLaw) switches on this history; the paper's laws
/// ignore it.

#include <limits>

namespace hytrack {

class ExtendedReference;

/// The impact history at the current hybrid time (t, j_r, j_x), kept by the simulator.
struct ImpactHistory {
  static constexpr double kNever = -std::numeric_limits<double>::infinity();

  int reference_jumps = 0;  ///< j_r: impacts of the reference since t0
  int plant_jumps = 0;      ///< j_x: impacts of the plant since t0
  double last_plant_impact = kNever;      ///< time of the plant's last impact
  double previous_plant_impact = kNever;  ///< and of the one before
  /// The reference's extensions past and before its impacts (null unless the law asked for them
  /// with TrackingLaw::ExtendedReferenceRequest()). Impact k is the reference's (k+1)-th after
  /// t0.
  const ExtendedReference* extended_reference = nullptr;

  /// Records a plant impact at t.
  void AddPlantImpact(double t) {
    previous_plant_impact = last_plant_impact;
    last_plant_impact = t;
    ++plant_jumps;
  }
};

}  // namespace hytrack
