#pragma once

#include <string>
#include <vector>

namespace hytrack::app {

/// The comma-separated cells of one line of hytrack's own CSVs (no quoting inside the numeric
/// columns it splits; a trailing '\r' is dropped).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

}  // namespace hytrack::app
