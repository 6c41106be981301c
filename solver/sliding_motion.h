#pragma once

/// @file
/// Sliding motions of a switched law on a switching surface s_i = 0 (Filippov's solutions,
/// with Utkin's equivalent control).
///
/// On either side of the surface the law applies one mode: m₊ where s_i > 0, m₋ where s_i < 0
/// (the other switching functions keep their signs). Only u differs between the two fields, so
/// ṡ_i is affine in u. If both fields point into the surface (ṡ₊ < 0 < ṡ₋) a solution can
/// neither stay on one side nor cross: it slides, with the convex combination
///   F = α F₊ + (1 − α) F₋,   u_eq = α u₊ + (1 − α) u₋,   α = ṡ₋ / (ṡ₋ − ṡ₊) ∈ (0, 1),
/// the one combination tangent to the surface. It leaves when α reaches 1 (ṡ₊ = 0: F₊ turns
/// away, into the positive side) or 0 (ṡ₋ = 0: into the negative side).

#include "hytrack/models/force.h"

namespace hytrack {

/// ṡ_i along the fields of the modes on the two sides of s_i = 0.
struct SurfaceRates {
  double positive = 0.0;  ///< ṡ₊, along the field of m₊
  double negative = 0.0;  ///< ṡ₋, along the field of m₋
};

/// What the two fields do at the surface.
enum class SurfaceKind {
  kTransversal,  ///< both fields cross it in the same direction (or one is tangent)
  kAttractive,   ///< both point into it: ṡ₊ < 0 < ṡ₋ (a sliding motion)
  kRepelling,    ///< both point away: ṡ₊ > 0 > ṡ₋
};

SurfaceKind ClassifySurface(const SurfaceRates& rates);

/// Filippov's weight of F₊, stabilised against drift: the α for which the combined field gives
/// ṡ = −k s (Baumgarte), α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋). With k = 0 or s = 0 it is Filippov's
/// α = ṡ₋/(ṡ₋ − ṡ₊). NaN when ṡ₊ = ṡ₋.
double SlidingWeight(double s, const SurfaceRates& rates, double stabilization);

/// The surface of an ongoing sliding motion: s_function = 0 between m₊ and m₋.
struct SlidingSurface {
  int function = -1;
  int mode_positive = 0;
  int mode_negative = 0;
  bool active() const { return function >= 0; }
};

}  // namespace hytrack
