#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// Writes the gnuplot scripts and data of the comparison figures into `dir` and, when gnuplot is
/// installed, renders each as PNG and SVG:
///  - fig2:         r and x (positions, velocities) under the dissipative law (Figure 2);
///  - fig3:         |x − r| and d_ε over time on a log scale (Figure 3);
///  - d_eps_all:    d_ε of every controller;
///  - impact_times: the impact times of both copies and the impact-time mismatch;
///  - roa_<law>:    for sweeps, the region-of-attraction heat map of each law.
/// The scripts read the CSVs written beside them, so a user can restyle and rerun them with
/// `gnuplot fig2.gp` in `dir`.
class FigureWriter {
 public:
  explicit FigureWriter(std::filesystem::path dir) : dir_(std::move(dir)) {}

  /// Returns a note for the user (e.g. that gnuplot is missing); empty when all went well.
  /// @throws std::runtime_error when a file cannot be written.
  std::string Write(const std::vector<ControllerRun>& runs, bool render) const;

  /// The heat maps of a sweep with two varying axes: for each controller, log10 d_ε(t_end) over
  /// the two axes (x1(0), x2(0) for the region of attraction, `prefix` "roa_"; any two keys,
  /// "map_") from <prefix><controller>.dat (written by the sweep) as .png/.svg, in the
  /// perceptually uniform viridis palette on one scale for every law, with each cell's verdict
  /// marked: a dot where the run converged, a ring where it was still converging at t_end.
  /// @throws std::runtime_error when a file cannot be written.
  /// `measure` names the mapped error in the title (d_ε by default).
  std::string WriteHeatMaps(const std::vector<std::string>& controllers, const std::string& prefix,
                            const std::pair<std::string, std::string>& keys, bool render,
                            const std::string& measure = "d_{/Symbol e}") const;

  /// The robustness curves of a sweep over one scenario key: d_eps_ultimate (log scale) and the
  /// fraction of runs that track (d_eps_ultimate ≤ 1 % of max(1, d_ε(0))) against the key, one curve per law, from robustness_<key>.dat
  /// (written by the sweep) as robustness_<key>.png/svg.
  /// @throws std::runtime_error when a file cannot be written.
  std::string WriteRobustness(const std::string& key, const std::vector<std::string>& controllers,
                              bool render) const;

  /// True when `gnuplot` can be run.
  static bool GnuplotAvailable();

 private:
  std::string Render(const std::string& figure) const;
  /// Renders `figures` when `render` and gnuplot is installed; the notes for the user.
  std::string RenderAll(const std::vector<std::string>& figures, bool render) const;
  std::filesystem::path dir_;
};

}  // namespace hytrack::app
