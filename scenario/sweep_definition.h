#pragma once

/// @file
/// What makes two sweeps the same sweep: the scenario, the grid, the laws, the method
/// and the build. A resumed sweep, a part of a sweep and a merge of parts check it, and name the
/// first thing that differs.

#include <string>
#include <vector>

#include "hytrack/scenario/sweep.h"

namespace hytrack {

/// The definition of one sweep, or of one part of it. Two definitions are the same sweep when
/// every field but `scenario_file` agrees; the scenario is compared as a YAML tree (comments and
/// layout do not count, a number's spelling does not: 0.5 equals 5e-1).
struct SweepDefinition {
  std::string kind = "sweep";     ///< the row layout (SweepCsvHeader's columns)
  std::string scenario_file;      ///< where the scenario was read (informational; "" = embedded)
  std::string scenario;           ///< the scenario's text ("" = the embedded paper example)
  std::vector<SweepAxis> axes;    ///< the grid, first axis slowest, as the sweep orders it
  std::vector<std::string> fixed; ///< --set KEY=WORD, the same at every point
  std::vector<std::string> controllers;  ///< the laws, in row order within a point
  std::string method;             ///< adams, bdf, affine, or "" for the scenario's
  std::string version;            ///< the hytrack version that computes the rows
  int part = 1;                   ///< this share of the grid, 1 ≤ part ≤ parts
  int parts = 1;                  ///< the grid's points p with p mod parts = part − 1

  /// The number of grid points (the product of the axes' n) and of rows per point.
  long Points() const;
  long RowsPerPoint() const { return static_cast<long>(controllers.size()); }
  /// Whether grid point `p` belongs to this part.
  bool InPart(long p) const { return p % parts == part - 1; }
  /// The number of grid points of this part.
  long PartPoints() const;
  /// The axis values of grid point `p` (first axis slowest).
  std::vector<double> Values(long p) const;

  /// A YAML document (every field; the scenario as one quoted string, byte for byte).
  std::string Serialize() const;
  /// Reads Serialize()'s output. @throws std::invalid_argument naming `where` and the field.
  static SweepDefinition Parse(const std::string& text, const std::string& where);

  /// "" when `other` is the same sweep, otherwise the first difference, naming the field and
  /// both values (this one's first): "axis 2 (gains.kd): 0.4:0.6:2, now 0.4:0.6:3", "scenario
  /// key gains.kp: 0.5, now 0.6". `compare_part` = false ignores part (a merge's parts).
  std::string Difference(const SweepDefinition& now, bool compare_part = true) const;
};

/// The hytrack version this library was built as (CMake's PROJECT_VERSION).
const char* HytrackVersion();

/// "KEY=LO:HI:N" (or "KEY=VALUE" when n = 1), with the shortest round-trip numbers.
std::string FormatAxis(const SweepAxis& axis);

}  // namespace hytrack
