#pragma once

/// @file
/// Parameter sweeps for a scenario of any model: the Cartesian grid of initial plant states and
/// numeric scenario keys, every point run for every law, one summary row per run (no arcs are
/// kept).

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/simulation_result.h"

namespace hytrack {

/// One swept quantity: n values from lo to hi inclusive (n = 1 means lo alone). The key is an
/// initial plant state, q\<i\>_0 or v\<i\>_0 (1-based, as the CSV's q1 and v1; x1_0 and x2_0 are
/// q1_0 and v1_0 of the paper's plant), or a ScenarioOverride key.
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

/// The coordinate an initial-state key names: q\<i\>_0 → (false, i − 1), v\<i\>_0 → (true, i − 1);
/// x1_0 and x2_0 are q1_0 and v1_0, x0.q.K and x0.v.K (0-based) the same coordinates. False for
/// any other key.
bool InitialStateKey(const std::string& key, bool* velocity, int* index);
/// The canonical name of an initial-state key (q\<i\>_0 or v\<i\>_0); other keys as given.
std::string CanonicalSweepKey(const std::string& key);

/// What a sweep runs; see RunSweep().
struct SweepOptions {
  /// The grid: initial-state axes first (q1_0 … qn_0, v1_0 … vn_0 as given), then the other keys
  /// in the order given; the first axis varies slowest.
  std::vector<SweepAxis> axes;
  /// Laws to run at every point; empty means the scenario's.
  std::vector<std::string> controllers;
  int threads = 1;  ///< worker threads, ≥ 1
  /// Output grid of each run; 0 (default) records only the jump rows and the last window that
  /// d_eps_ultimate is measured on, which is all a summary needs and does not change the
  /// computed trajectory.
  double output_dt = 0.0;
  /// Replaces the scenario's solver.method when set (e.g. kAffine for throughput); a point whose
  /// model the method does not apply to becomes an invalid_input row.
  std::optional<IntegrationMethod> method;
  /// Laws the caller adds by name (e.g. Python laws), next to the registry's and the scenario's.
  std::map<std::string, std::function<std::shared_ptr<const TrackingLaw>(const ControllerSpec&, const LawSetup&)>>
      extra_laws;

  /// threads ≥ 1, output_dt ≥ 0, valid axes, no key twice.
  bool IsValid(std::string* error) const;
};

/// The summary of one run of a sweep: sweep.csv's columns.
struct SweepRow {
  long point = 0;              ///< index of the grid point (first axis slowest)
  std::vector<double> values;  ///< the axis values, in SweepGrid::axes() order
  std::string controller;
  /// ToString(SimulationStatus), or "invalid_input" when this point's scenario is not valid.
  std::string status = "reached_end";
  bool converged = false;
  std::string verdict = "not_converging";  ///< TrackingEvaluation::verdict, or invalid_input
  double d_eps_initial = 0.0;
  double d_eps_final = 0.0;
  double d_eps_ultimate = 0.0;      ///< max d_ε over the last window (Scenario::UltimateWindow)
  double time_to_converge = std::numeric_limits<double>::quiet_NaN();  ///< TrackingEvaluation's [s]
  double e_euclid_initial = 0.0;    ///< |x − r| at the start
  double e_euclid_final = 0.0;      ///< and at the end
  long reference_impact_count = 0;
  long plant_impact_count = 0;
  long missed_impacts = 0;
  long extra_impacts = 0;
  double max_impact_mismatch = 0.0;   ///< max |t_x − t_r| over matched impact pairs [s]
  double last_impact_mismatch = 0.0;  ///< |t_x − t_r| of the last matched pair [s]
  long contacts = 0;  ///< persistent-contact phases entered
  long sliding = 0;   ///< sliding motions on the law's switching surfaces
  double end_time = 0.0;
  /// Theorem 2's conditions for this point's gains (TheoremTwoConditions): "1", "0", or "n/a"
  /// for a law that does not claim them (PD).
  std::string theorem_two = "n/a";
  double u_requested_max = 0.0;     ///< the largest |u_i| the law asked for
  double saturated_fraction = 0.0;  ///< the fraction of the run with an input saturated
  std::string message;  ///< why the run ended early, or the build error of this point
};

/// The values of grid point `point` of the Cartesian grid of `axes` (first axis slowest).
std::vector<double> GridValues(const std::vector<SweepAxis>& axes, long point);

/// The sweep's grid and its point → values map.
class SweepGrid {
 public:
  /// The options' axes, keys canonical, initial-state axes first.
  /// @throws std::invalid_argument when the options are not valid.
  explicit SweepGrid(const SweepOptions& options);
  long size() const { return size_; }
  const std::vector<SweepAxis>& axes() const { return axes_; }
  /// The axis values of grid point `point` ∈ [0, size()).
  std::vector<double> Values(long point) const;

 private:
  std::vector<SweepAxis> axes_;
  long size_ = 1;
};

/// The CSV header: the axes' keys, then `controller,status,converged,verdict,d_eps_initial,
/// d_eps_final,d_eps_ultimate,time_to_converge,e_euclid_initial,e_euclid_final,
/// reference_impact_count,plant_impact_count,missed_impacts,extra_impacts,max_impact_mismatch,
/// last_impact_mismatch,contacts,sliding,end_time,theorem_two,u_requested_max,
/// saturated_fraction,message`.
std::string SweepCsvHeader(const SweepGrid& grid);
/// One CSV line (with its newline); numbers as FormatShortest, the message quoted when it holds
/// a comma or a quote.
std::string SweepCsvLine(const SweepRow& row);

/// Runs the points `first`, `first + stride`, … of the grid (all of them by default; MPI ranks
/// pass their rank and the world size) with `options.threads` threads. Rows reach `sink` in
/// increasing point order, laws in order within a point, whatever the thread count, so memory
/// stays flat however large the grid. `progress(done, total)` is called from the thread that
/// delivers rows. `keep_going`, when given, is asked after each delivered point; false starts no
/// new point (those running finish and are delivered). A point whose overrides make the
/// scenario invalid gives rows with status invalid_input and the message; nothing throws for one
/// bad point. An exception from `sink` stops the sweep and is rethrown once the workers have
/// finished. @throws std::invalid_argument when the options or the base scenario are not valid.
void RunSweep(const ScenarioDocument& document, const SweepOptions& options,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long done, long total)>& progress = {}, long first = 0, long stride = 1,
              const std::function<bool()>& keep_going = {});

/// The same for an explicit, increasing list of grid points (a resumed sweep's missing points,
/// one rank's share of them): rows reach `sink` in the list's order; `progress(done, total)`
/// counts the list. @throws std::invalid_argument when a point is outside the grid or the list
/// does not increase.
void RunSweep(const ScenarioDocument& document, const SweepOptions& options, const std::vector<long>& points,
              const std::function<void(const SweepRow&)>& sink,
              const std::function<void(long done, long total)>& progress = {},
              const std::function<bool()>& keep_going = {});

}  // namespace hytrack
