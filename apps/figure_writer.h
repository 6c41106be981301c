#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// Writes the gnuplot scripts and data of the figures into `dir` and, when gnuplot is installed,
/// renders each as PNG and SVG. Every law has one colour in every figure (a palette that prints
/// in grey), the reference is black; axes carry the model's units; lines break at jumps instead
/// of drawing them as vertical segments. For a comparison:
///  - joints:       every coordinate q_i and v_i of the plant under each law, with the reference;
///  - gap:          the plant's gap g_N under each law;
///  - errors:       |x − r| of each law on a log scale;
///  - d_eps_all:    d_ε of each law on a log scale;
///  - lyapunov:     Theorem 2's V (the evaluation's yardstick) of each law on a log scale;
///  - impact_times: the impact times of both copies and the impact-time mismatch;
///  - phase_plane:  per law, v_1 against q_1 (plant and reference) and the error's;
/// and for the paper's 1-DOF plant also its Figure 2 (r and x under law (12), fig2) and
/// Figure 3 (|x − r| and d_ε, fig3). For a sweep: the heat maps and robustness curves. The
/// scripts read the data written beside them (<law>.fig.dat, a thinned copy of <law>.csv with a
/// break at every jump), so a user can restyle and rerun them with `gnuplot joints.gp` in `dir`.
class FigureWriter {
 public:
  explicit FigureWriter(std::filesystem::path dir) : dir_(std::move(dir)) {}

  /// The comparison's figures from the runs' CSVs in `dir`. Returns a note for the user (e.g.
  /// that gnuplot is missing); empty when all went well.
  /// @throws std::runtime_error when a file cannot be read or written.
  std::string Write(const Scenario& scenario, const std::vector<ControllerRun>& runs, bool render) const;

  /// The heat maps of a sweep with two varying axes: for each law, log10 d_ε(t_end) over the two
  /// axes ("roa_" over two initial-state coordinates: the region of attraction; "map_" over any
  /// other two keys) from <prefix><law>.dat (written by the sweep) as .png/.svg, in the
  /// perceptually uniform viridis palette on one scale for every law, with each cell's verdict
  /// marked: a dot where the run converged, a ring where it was still converging at t_end.
  /// `labels` are the axes' labels with their units (SweepAxisLabel).
  /// @throws std::runtime_error when a file cannot be written.
  std::string WriteHeatMaps(const std::vector<std::string>& controllers, const std::string& prefix,
                            const std::pair<std::string, std::string>& labels, bool render) const;

  /// The robustness curves of a sweep over one scenario key: d_eps_ultimate (log scale) and the
  /// fraction of runs that track (d_eps_ultimate ≤ 1 % of max(1, d_ε(0))) against the key, one
  /// curve per law, from robustness_<key>.dat (written by the sweep) as robustness_<key>.png/svg.
  /// @throws std::runtime_error when a file cannot be written.
  std::string WriteRobustness(const std::string& key, const std::string& label, const std::vector<std::string>& controllers,
                              bool render) const;

  /// True when `gnuplot` can be run.
  static bool GnuplotAvailable();

 private:
  std::string Render(const std::string& figure) const;
  /// Renders `figures` when `render` and gnuplot is installed; the notes for the user.
  std::string RenderAll(const std::vector<std::string>& figures, bool render) const;
  std::filesystem::path dir_;
};

/// The label of a sweep axis with its unit: "q_1(0) [m]" for q1_0 of a model whose q_1 is in
/// m, "gains.kp [1/s^2]", "implementation.delay [s]"; `units` are the model's coordinate units.
std::string SweepAxisLabel(const std::string& key, const std::vector<std::string>& units);

}  // namespace hytrack::app
