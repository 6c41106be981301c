#pragma once

#include <string>

#include "sweep_command.h"

namespace hytrack::app {

/// `hytrack sweep --scenario FILE` for an n-DOF scenario (issue 21): the Cartesian grid of the
/// `--set KEY=LO:HI:N` axes (any numeric key: `x0.q.0`, `gains.kp`, `model.restitution`, …),
/// each point run with the computed-torque PD on `-j` threads, one row per point in grid order
/// in DIR/sweep.csv: the axis values, then `controller,status,converged,e_euclid_final,
/// e_euclid_initial,reference_impacts,plant_impacts,missed_impacts,extra_impacts,
/// last_impact_mismatch,max_impact_mismatch,contacts,end_time,message`. `converged`: the run
/// reached its end, every reference impact has its plant impact and no extra one, and
/// |x − r|(t_end) ≤ 1e-3 · max(1, |x − r|(0)) (the Euclidean stand-in until d_ε is carried over
/// to n DOF, issue 22). With two varying axes, a heat map map_pd.png of log₁₀ |x − r|(t_end),
/// converged cells dotted. Exit 0, 2 (bad input, nothing written) or 4.
int RunMechanicalSweep(const SweepCommandOptions& options, const std::string& text);

}  // namespace hytrack::app
