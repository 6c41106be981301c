#pragma once

/// @file
/// The plant at the constraint: impact accumulation (Zeno), the constrained phase of (1)–(2)
/// and lift-off. HybridSimulator applies these rules; SimulatorOptions::zeno_height explains
/// why accumulation is extrapolated rather than bounced to the end.

#include <algorithm>

namespace hytrack {

/// After an impact with post-impact speed v⁺ under the acceleration a = f + u at the
/// constraint: the impacts accumulate when a < 0 and the next bounce would rise at most
/// zeno_height, v⁺²/(2|a|) ≤ zeno_height.
inline bool ImpactsAccumulate(double post_speed, double acceleration, double zeno_height) {
  return acceleration < 0.0 && post_speed * post_speed <= 2.0 * (-acceleration) * zeno_height;
}

/// The accumulation time of the remaining bounces under constant a < 0 with restitution ε: the
/// geometric series of flight times 2v⁺ε^k/|a| sums to t∞ = t + 2v⁺/(|a|(1 − ε)); t when ε = 1.
inline double AccumulationTime(double t, double post_speed, double acceleration,
                               double restitution) {
  return restitution < 1.0 ? t + 2.0 * post_speed / (-acceleration * (1.0 - restitution)) : t;
}

/// The contact force λ of (2) on a plant that rests on the constraint: what holds it there,
/// max(0, −(f + u)); it lifts off when f + u turns positive. Zero when not stuck.
inline double ContactForce(double force_plus_input, bool stuck) {
  return stuck ? std::max(0.0, -force_plus_input) : 0.0;
}

}  // namespace hytrack
