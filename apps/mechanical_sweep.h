#pragma once

#include <string>

#include "sweep_command.h"

namespace hytrack::app {

/// `hytrack sweep --scenario FILE` for an n-DOF scenario (issue 21): the Cartesian grid of the
/// `--set KEY=LO:HI:N` axes (any numeric key: `x0.q.0`, `gains.kp`, `model.restitution`,
/// `implementation.sample_period`, …), each point run with the computed-torque PD on `-j`
/// threads (RunMechanicalSweep), one row per point in grid order in DIR/sweep.csv: the axis
/// values, then `controller,status,converged,e_euclid_final,e_euclid_initial,reference_impacts,
/// plant_impacts,missed_impacts,extra_impacts,last_impact_mismatch,max_impact_mismatch,contacts,
/// end_time,u_requested_max,saturated_fraction,message` (MechanicalSweepRow). With two varying
/// axes, a heat map map_pd.png of log₁₀ |x − r|(t_end), converged cells dotted. Under mpirun the
/// points are split across the `ranks` (point p on rank p mod ranks) and rank 0 writes the same
/// files; with one process SIGINT/SIGTERM keep the rows done (exit 130/143). Exit 0, 2 (bad
/// input, nothing written) or 4.
int RunMechanicalSweepCommand(const SweepCommandOptions& options, const std::string& text, int rank = 0,
                              int ranks = 1);

}  // namespace hytrack::app
