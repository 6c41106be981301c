#pragma once

/// @file
/// Sweeps of an n-DOF scenario (issue 21): the Cartesian grid of numeric keys (`x0.q.0`,
/// `gains.kp`, `model.restitution`, `implementation.sample_period`, …), every point run with the
/// computed-torque PD, one summary row per point. The library part of `hytrack sweep` for
/// n-DOF scenarios (threads; the command line adds MPI ranks) and of Python's sweep().

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// The summary of one n-DOF run of a sweep.
struct MechanicalSweepRow {
  long point = 0;              ///< index of the grid point (first axis slowest)
  std::vector<double> values;  ///< the axis values, in axis order
  std::string controller = "pd";  ///< the law (rows of one point: one per law, in the sweep's order)
  std::string status;          ///< SimulationStatus name, or "invalid_input" for a point that does not build
  /// As for one DOF: the run reached t_end, the plant is not in persistent contact at the end,
  /// and d_ε(t_end) ≤ 1e-3 · max(1, d_ε(t0)) (d_ε of MechanicalDistance).
  bool converged = false;
  double d_eps_final = 0.0, d_eps_initial = 0.0;  ///< d_ε at the end and the start (NaN: invalid)
  double e_final = 0.0, e_initial = 0.0;  ///< |x − r| at the end and the start (NaN: invalid)
  long reference_impacts = 0, plant_impacts = 0, missed_impacts = 0, extra_impacts = 0;
  double last_impact_mismatch = 0.0, max_impact_mismatch = 0.0;
  long contacts = 0;  ///< persistent-contact phases entered
  long sliding = 0;   ///< sliding motions on the law's switching surfaces
  double end_time = 0.0, u_requested_max = 0.0, saturated_fraction = 0.0;
  std::string message;  ///< the run's message, or why the point is invalid
};

/// What an n-DOF sweep runs.
struct MechanicalSweepOptions {
  std::vector<SweepAxis> axes;  ///< at least one; the first varies slowest
  int threads = 1;              ///< ≥ 1
  std::optional<IntegrationMethod> method;  ///< replaces the scenario's solver.method
  /// The laws run at every point (MechanicalScenario::SelectLaws); empty: the scenario's.
  std::vector<std::string> controllers;
  /// Keys set to the same value at every point, before the axes' values (`--set KEY=WORD`,
  /// Python's set= and controllers= entries with options).
  std::vector<ScenarioOverride> fixed;
  /// Valid axes (at least one), threads ≥ 1.
  bool IsValid(std::string* error) const;
  /// Number of grid points, the product of the axes' n.
  long Points() const;
  /// The values of point p (first axis slowest).
  std::vector<double> Values(long p) const;
};

/// Runs the points rank, rank + ranks, … of the grid (each point with every law, a row per law) (each with its own noise stream,
/// PointSeed(implementation.seed, point)) (all of them by default) on
/// options.threads threads and gives each row to `on_row` in grid order, from the calling
/// thread. `keep_going` (optional) is asked before each new point; false stops the sweep (the
/// points running finish and are delivered). A point whose values make the scenario invalid is
/// an invalid_input row, not an error.
/// @throws std::invalid_argument when the options are not valid or the base scenario is not.
void RunMechanicalSweep(const std::string& text, const std::string& source, const MechanicalSweepOptions& options,
                        const std::function<void(const MechanicalSweepRow&)>& on_row, int rank = 0, int ranks = 1,
                        const std::function<bool()>& keep_going = nullptr);
/// The same for an explicit, increasing list of grid points (a resumed sweep's missing points,
/// one rank's share of them), delivered in the list's order.
/// @throws std::invalid_argument when a point is outside the grid or the list does not increase.
void RunMechanicalSweep(const std::string& text, const std::string& source, const MechanicalSweepOptions& options,
                        const std::vector<long>& points, const std::function<void(const MechanicalSweepRow&)>& on_row,
                        const std::function<bool()>& keep_going = nullptr);

/// sweep.csv's header for these axes, and one row (both with "\n").
std::string MechanicalSweepCsvHeader(const std::vector<SweepAxis>& axes);
std::string MechanicalSweepCsvLine(const MechanicalSweepRow& row);

}  // namespace hytrack
