#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hytrack::app {

/// A MATLAB file (MAT 5, zlib-compressed; matio) holding each run's arc and event log and the
/// summary, for users of MATLAB and the HyEQ toolbox:
///  - `<law>` (the law's name with every character that is not a letter, a digit or '_'
///    replaced by '_'): a struct with one N×1 double field per column of `<law>.csv` (t, j_r,
///    j_x, r1, r2, x1, x2, u, mode, e_euclid, d_eps, V; `sliding_mode` beside `mode`, −1 off a
///    sliding motion) and the field `events`, a struct with one field per column of
///    `<law>.events.csv` (numbers as doubles, kind, copy and reason as cell arrays of strings);
///  - `summary_json`: summary.json as text, for `jsondecode`.
/// Read back with `s = load('results.mat'); s.dissipative.x1` or scipy.io.loadmat.
class MatFileWriter {
 public:
  /// Reads `<law>.csv` and `<law>.events.csv` in `dir` for each of `laws`.
  MatFileWriter(std::filesystem::path dir, std::vector<std::string> laws)
      : dir_(std::move(dir)), laws_(std::move(laws)) {}

  /// Writes dir/results.mat through a temporary file and a rename.
  /// @throws std::runtime_error naming the file when a CSV cannot be read or the file cannot be
  ///         written.
  void Write(const std::string& summary_json) const;

  /// Writes dir/sweep.mat from dir/sweep.csv: the struct `sweep` with one field per column
  /// (numbers as N×1 doubles, controller, status, verdict, theorem_two and message as cell
  /// arrays of strings; a field's name is its column's with '.' and other characters that
  /// MATLAB refuses as '_'). @throws std::runtime_error as Write().
  static void WriteSweep(const std::filesystem::path& dir);

  /// The MATLAB variable name of a law.
  static std::string VariableName(const std::string& law);

 private:
  std::filesystem::path dir_;
  std::vector<std::string> laws_;
};

}  // namespace hytrack::app
