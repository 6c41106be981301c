#pragma once

#include <string>

#include "sweep_command.h"

namespace hytrack::app {

/// `hytrack sweep --scenario FILE` for an n-DOF scenario (issues 21, 22): the Cartesian grid of
/// the `--set KEY=LO:HI:N` axes (any numeric key: `x0.q.0`, `gains.kp`, `model.restitution`,
/// `implementation.sample_period`, …), each point run with every law of the scenario (or
/// `--controllers`) on `-j` threads (RunMechanicalSweep), one row per point and law in grid
/// order in DIR/sweep.csv (MechanicalSweepCsvHeader). With two varying axes, heat maps
/// map_<law>.png of log₁₀ d_ε(t_end), converged cells dotted. The journal, --resume, --part and
/// MPI ranks as for 1-DOF sweeps (RunSweepSession). Exit 0, 2 (bad input, nothing written), 4,
/// 130/143.
int RunMechanicalSweepCommand(const SweepCommandOptions& options, const std::string& text, int rank = 0,
                              int ranks = 1);

}  // namespace hytrack::app
