#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hytrack/scenario/sweep_definition.h"

namespace hytrack::app {

/// A sweep's files written from its rows in grid order: the single place that turns rows into
/// `sweep.csv` and the figures' data, whether the rows come straight from the runs, from a
/// resumed sweep's journal or from the parts `hytrack sweep-merge` joins, so that the three
/// write the same bytes.
///
/// With `figures`: with exactly two axes of more than one value, the heat-map data
/// (<prefix><law>.dat: roa_ over two initial-state coordinates, the region of attraction;
/// map_ over any other two keys) and, for a sweep of one scenario key at a fixed initial state,
/// robustness_<key>.dat; Finish() draws them. Without (a part, an interrupted sweep): sweep.csv
/// alone.
class SweepOutput {
 public:
  /// `units`: the model's coordinate units, for the figures' axis labels (empty: none).
  /// @throws std::runtime_error when the files cannot be created.
  SweepOutput(const std::filesystem::path& dir, const SweepDefinition& definition, bool figures,
              std::vector<std::string> units = {});

  /// The CSV header the definition's sweep writes (with its newline).
  static std::string Header(const SweepDefinition& definition);

  /// One point's rows (RowsPerPoint() CSV lines, each with its newline), in grid order.
  void Add(const std::string& rows);
  /// Closes the files and, with figures, writes the scripts and renders them when `render`.
  /// Returns the notes for stderr (refused runs, gnuplot missing, runs ended by the reference).
  /// @throws std::runtime_error when a file cannot be written.
  std::string Finish(bool render);

  long rows() const { return rows_; }
  long converged() const { return converged_; }
  /// Rows with converged = 1, by law.
  const std::map<std::string, long>& converged_by_law() const { return converged_by_law_; }
  /// Rows with status reference_violates_assumption_1.
  long reference_failures() const { return reference_failures_; }
  /// What Finish() drew, for the summary line: " and the heat maps roa_*", or "".
  std::string FiguresWritten(bool render) const;

 private:
  struct Tally {
    double ultimate = 0.0;
    double tracking = 0.0;
    double runs = 0.0;
  };
  void AddLine(const std::string& line);
  void AddRobustness(const std::vector<std::string>& f);

  SweepDefinition definition_;
  std::filesystem::path dir_;
  std::vector<std::string> units_;
  std::ofstream csv_;
  long rows_ = 0, converged_ = 0, reference_failures_ = 0, invalid_rows_ = 0;
  std::string first_invalid_;  // where the first refused run was, and why
  std::map<std::string, long> converged_by_law_;
  // heat map
  bool heat_map_ = false;
  std::pair<std::size_t, std::size_t> map_axes_{0, 1};
  std::string map_prefix_ = "roa_";
  std::map<std::string, std::unique_ptr<std::ofstream>> maps_;
  std::map<std::string, std::pair<bool, double>> last_slow_;
  // robustness curves
  std::string robustness_key_;
  std::size_t robustness_axis_ = 0;
  std::map<double, std::map<std::string, Tally>> robustness_;
};

}  // namespace hytrack::app
