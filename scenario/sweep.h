#pragma once

/// @file
/// Parameter sweeps: the Cartesian grid of initial plant states and numeric scenario keys, every
/// point run for every controller, one summary row per run (no arcs are kept).

#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/simulation_result.h"

namespace hytrack {

/// One swept quantity: n values from lo to hi inclusive (n = 1 means lo alone). The key is
/// "x1_0" or "x2_0" for the plant's initial state, otherwise a ScenarioOverride key.
struct SweepAxis {
  std::string key;
  double lo = 0.0;
  double hi = 0.0;
  int n = 1;

  /// The i-th value, lo + i·(hi − lo)/(n − 1); the last one is hi exactly.
  double Value(int i) const;
  /// Finite lo, hi; n ≥ 1; lo == hi when n == 1; a non-empty key.
  bool IsValid(std::string* error) const;
  /// Parses "KEY=LO:HI:N" (or "KEY=VALUE"). @throws std::invalid_argument naming the text.
  static SweepAxis Parse(const std::string& text);
};

/// What a sweep runs; see RunSweep().
struct SweepOptions {
  /// The grid; x1_0 and x2_0 default to the scenario's x0 when not given. The first axis varies
  /// slowest.
  std::vector<SweepAxis> axes;
  /// Controllers to run at every point (registry names); empty means the scenario's.
  std::vector<std::string> controllers;
  int threads = 1;  ///< worker threads, ≥ 1
  /// Output grid of each run; 0 (default) records only the jump rows and the end points, which
  /// is all a summary needs and does not change the computed trajectory.
  double output_dt = 0.0;
  /// Replaces the scenario's solver.method when set (e.g. kAffine for throughput); a point whose
  /// model the method does not apply to becomes an invalid_input row.
  std::optional<IntegrationMethod> method;

  /// threads ≥ 1, output_dt ≥ 0, valid axes, known controllers.
  bool IsValid(std::string* error) const;
  /// Laws the caller adds by name (e.g. Python laws), next to the registry's and the scenario's.
  std::map<std::string, std::function<std::shared_ptr<const TrackingController>(const ControllerSpec&)>>
      extra_laws;
};

/// The summary of one run of a sweep.
struct SweepRow {
  long point = 0;              ///< index of the grid point (first axis slowest)
  std::vector<double> values;  ///< the axis values, in SweepOptions::axes order (x1_0, x2_0 first)
  std::string controller;
  /// ToString(SimulationStatus), or "invalid_input" when this point's scenario is not valid.
  std::string status = "reached_end";
  bool converged = false;
  double d_eps_initial = 0.0;
  double d_eps_final = 0.0;
  int plant_impacts = 0;
  int reference_impacts = 0;
  int missed_impacts = 0;
  int extra_impacts = 0;
  double max_impact_mismatch = 0.0;    ///< max |t_x − t_r| over matched impact pairs [s]
  double final_impact_mismatch = 0.0;  ///< |t_x − t_r| of the last matched pair [s]
  double end_time = 0.0;
  double d_eps_ultimate = 0.0;      ///< max d_ε over the last window (Scenario::UltimateWindow)
  double u_requested_max = 0.0;     ///< the largest |u| the law asked for
  double saturated_fraction = 0.0;  ///< the fraction of the run with |u| saturated
  /// Theorem 2's conditions (P = Pᵀ ≻ 0 and the LMI (13)) for this point's gains: "1", "0", or
  /// "n/a" for a law that does not claim them (PD).
  std::string theorem_two = "n/a";
  std::string verdict = "not_converging";  ///< TrackingEvaluation::verdict, or invalid_input
  double time_to_converge = std::numeric_limits<double>::quiet_NaN();  ///< TrackingEvaluation's [s]
  std::string message;  ///< why the run ended early, or the build error of this point
};

/// The values of grid point `point` of the Cartesian grid of `axes` (first axis slowest).
std::vector<double> GridValues(const std::vector<SweepAxis>& axes, long point);

/// The sweep's grid and its point → values map.
class SweepGrid {
 public:
  /// Puts x1_0 and x2_0 first (from `options.axes` or the scenario's x0).
  /// @throws std::invalid_argument when the options are not valid.
  SweepGrid(const SweepOptions& options, const State& x0);
  long size() const { return size_; }
  const std::vector<SweepAxis>& axes() const { return axes_; }
  /// The axis values of grid point `point` ∈ [0, size()).
  std::vector<double> Values(long point) const;

 private:
  std::vector<SweepAxis> axes_;
  long size_ = 1;
};

/// The CSV header: `x1_0,x2_0,` the swept keys, then `controller,status,converged,d_eps_final,
/// plant_impacts,max_impact_mismatch,d_eps_initial,reference_impacts,missed_impacts,extra_impacts,
/// final_impact_mismatch,end_time,theorem_two,d_eps_ultimate,u_requested_max,saturated_fraction,
/// verdict,time_to_converge`.
std::string SweepCsvHeader(const SweepGrid& grid);
/// One CSV line (with its newline); numbers with 17 significant digits.
std::string SweepCsvLine(const SweepRow& row);

/// Runs the points `first`, `first + stride`, … of the grid (all of them by default; MPI ranks
/// pass their rank and the world size) with `options.threads` threads. Rows reach `sink` in
/// increasing point order, controllers in order within a point, whatever the thread count, so
/// memory stays flat however large the grid. `progress(done, total)` is called from the thread
/// that delivers rows. A point whose overrides make the scenario invalid gives rows with status
/// invalid_input and the message; nothing throws for one bad point. An exception from `sink`
/// stops the sweep and is rethrown once the workers have finished.
/// @throws std::invalid_argument when the options or the base scenario are not valid.
void RunSweep(const ScenarioDocument& document, const SweepOptions& options,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long done, long total)>& progress = {}, long first = 0,
              long stride = 1);

/// The same for an explicit, increasing list of grid points (a resumed sweep's missing points,
/// one rank's share of them): rows reach `sink` in the list's order; `progress(done, total)`
/// counts the list. @throws std::invalid_argument when a point is outside the grid or the list
/// does not increase.
void RunSweep(const ScenarioDocument& document, const SweepOptions& options, const std::vector<long>& points,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long done, long total)>& progress = {});

}  // namespace hytrack
