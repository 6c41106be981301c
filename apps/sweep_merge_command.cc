#include "sweep_merge_command.h"

#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep_definition.h"
#include "sweep_session.h"
#include "staged_directory.h"
#include "sweep_output.h"

namespace hytrack::app {
namespace fs = std::filesystem;
namespace {

std::string PartName(const SweepDefinition& d) { return std::to_string(d.part) + "/" + std::to_string(d.parts); }

// The CSV text a row of grid point p starts with: its axis values.
std::string RowPrefix(const SweepDefinition& d, long p) {
  std::string prefix;
  for (double v : d.Values(p)) prefix += FormatShortest(v) + ",";
  return prefix;
}

}  // namespace

CLI::App* AddSweepMergeCommand(CLI::App& app, SweepMergeOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "sweep-merge",
      "Join the parts of one sweep (hytrack sweep --part K/N --out DIR_K) into the sweep.csv and\n"
      "figures an undivided sweep writes, byte for byte.");
  cmd->add_option("parts", o->parts, "the part directories, in any order")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "output directory (replaced as a whole)")->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "write the heat-map scripts and data but do not render");
  return cmd;
}

int RunSweepMerge(const SweepMergeOptions& o) {
  std::ostream& err = std::cerr;
  std::vector<SweepDefinition> definitions;
  std::map<int, std::size_t> by_part;
  try {
    for (const std::string& dir : o.parts) {
      const fs::path file = fs::path(dir) / "part.yaml";
      std::ifstream in(file, std::ios::binary);
      if (!in) {
        throw std::invalid_argument(dir + ": no part.yaml, so not a complete part of a sweep (a part that was "
                                    "interrupted is finished by `hytrack sweep ... --part K/N --resume`)");
      }
      definitions.push_back(SweepDefinition::Parse(
          std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), file.string()));
      const SweepDefinition& d = definitions.back();
      const SweepDefinition& first = definitions.front();
      if (d.parts != first.parts) {
        throw std::invalid_argument(dir + " is part " + PartName(d) + ", but " + o.parts[0] + " is part " +
                                    PartName(first) + ": parts of one sweep share N");
      }
      const std::string difference = first.Difference(d, false);
      if (!difference.empty()) {
        throw std::invalid_argument(dir + " (part " + PartName(d) + ") is a part of another sweep than " + o.parts[0] +
                                    ": " + difference);
      }
      const auto [it, added] = by_part.emplace(d.part, definitions.size() - 1);
      if (!added) throw std::invalid_argument("part " + PartName(d) + " is given twice: " + o.parts[it->second] + " and " + dir);
    }
    std::string missing;
    for (int k = 1; k <= definitions.front().parts; ++k) {
      if (!by_part.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(definitions.front().parts);
    }
    if (!missing.empty()) throw std::invalid_argument("part(s) " + missing + " missing: every part of the sweep is needed");
  } catch (const std::invalid_argument& e) {
    err << "hytrack sweep-merge: " << e.what() << "\n";
    return 2;
  }
  SweepDefinition whole = definitions.front();
  whole.part = whole.parts = 1;
  const int parts = definitions.front().parts;
  try {
    StagedDirectory staged(o.out);
    SweepOutput output(staged.path(), whole, true, ModelUnits(whole));
    const std::string header = SweepOutput::Header(whole);
    std::vector<std::unique_ptr<std::ifstream>> in;
    std::vector<std::string> names;
    for (int k = 1; k <= parts; ++k) {
      names.push_back((fs::path(o.parts[by_part.at(k)]) / "sweep.csv").string());
      in.push_back(std::make_unique<std::ifstream>(names.back(), std::ios::binary));
      std::string line;
      if (!std::getline(*in.back(), line) || line + "\n" != header) {
        throw std::runtime_error(names.back() + ": its header is not the sweep's (" + header.substr(0, header.size() - 1) + ")");
      }
    }
    const long per_point = whole.RowsPerPoint();
    for (long p = 0; p < whole.Points(); ++p) {
      const std::size_t k = static_cast<std::size_t>(p % parts);
      const std::string prefix = RowPrefix(whole, p);
      std::string rows;
      for (long c = 0; c < per_point; ++c) {
        std::string line;
        if (!std::getline(*in[k], line) || in[k]->eof()) {
          throw std::runtime_error(names[k] + " ends before grid point " + std::to_string(p) + " (part " +
                                   std::to_string(k + 1) + "/" + std::to_string(parts) + " has " +
                                   std::to_string(definitions[by_part.at(static_cast<int>(k) + 1)].PartPoints()) + " points)");
        }
        if (line.rfind(prefix, 0) != 0) {
          throw std::runtime_error(names[k] + ": the row '" + line.substr(0, 60) + "...' is not grid point " +
                                   std::to_string(p) + " (" + prefix.substr(0, prefix.size() - 1) + ")");
        }
        rows += line + "\n";
      }
      output.Add(rows);
    }
    for (std::size_t k = 0; k < in.size(); ++k) {
      std::string line;
      if (std::getline(*in[k], line)) throw std::runtime_error(names[k] + " has more rows than its part's points");
    }
    const std::string note = output.Finish(!o.no_plots);
    staged.Commit();
    std::cout << "sweep-merge: " << parts << " parts, " << whole.Points() << " points x " << per_point
              << (per_point == 1 ? " controller" : " controllers") << " = " << output.rows() << " rows\nwrote "
              << (staged.target() / "sweep.csv").string() << output.FiguresWritten(!o.no_plots) << "\n";
    if (!note.empty()) err << note;
  } catch (const std::exception& e) {
    err << "hytrack sweep-merge: " << e.what() << "\n";
    return 4;
  }
  return 0;
}

}  // namespace hytrack::app
