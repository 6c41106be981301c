#pragma once

/// @file
/// The plant at the constraint: impact accumulation (Zeno) and the start of persistent contact,
/// in the constraint's normal direction. SimulatorOptions::zeno_height explains why
/// accumulation is extrapolated rather than bounced to the end.

namespace hytrack {

/// After an impact with post-impact normal velocity γ⁺ under the normal acceleration γ̇ of the
/// free flow at the constraint: the impacts accumulate when γ̇ < 0 and the next bounce would
/// rise at most zeno_height, γ⁺²/(2|γ̇|) ≤ zeno_height. For the 1-DOF plant γ⁺ = x2⁺ and
/// γ̇ = f + u.
inline bool ImpactsAccumulate(double post_speed, double acceleration, double zeno_height) {
  return acceleration < 0.0 && post_speed * post_speed <= 2.0 * (-acceleration) * zeno_height;
}

/// The accumulation time of the remaining bounces under constant γ̇ < 0 with restitution ε: the
/// geometric series of flight times 2γ⁺ε^k/|γ̇| sums to t∞ = t + 2γ⁺/(|γ̇|(1 − ε)); t when ε = 1.
inline double AccumulationTime(double t, double post_speed, double acceleration, double restitution) {
  return restitution < 1.0 ? t + 2.0 * post_speed / (-acceleration * (1.0 - restitution)) : t;
}

}  // namespace hytrack
