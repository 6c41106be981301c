#include "sweep_output.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "csv_line.h"
#include "figure_writer.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::app {

// The columns after the axes' (SweepCsvHeader).
enum Column : std::size_t {
  kController = 0,
  kStatus = 1,
  kConverged = 2,
  kVerdict = 3,
  kDepsInitial = 4,
  kDepsFinal = 5,
  kDepsUltimate = 6,
  kColumns = 23,
};

std::string SweepOutput::Header(const SweepDefinition& d) {
  SweepOptions options;
  options.axes = d.axes;
  return SweepCsvHeader(SweepGrid(options));
}

SweepOutput::SweepOutput(const std::filesystem::path& dir, const SweepDefinition& definition, bool figures,
                         std::vector<std::string> units)
    : definition_(definition), dir_(dir), units_(std::move(units)), csv_(dir / "sweep.csv") {
  if (!csv_) throw std::runtime_error("cannot write " + (dir / "sweep.csv").string());
  csv_ << Header(definition);
  if (!figures) return;
  const std::vector<SweepAxis>& axes = definition.axes;
  // A heat map when exactly two axes have more than one value: over the initial state
  // (roa_<law>, the region of attraction) or over any two keys (map_<law>, e.g. a gain sweep).
  std::vector<std::size_t> varying;
  bool state_varies = false;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    bool velocity = false;
    int index = 0;
    const bool state = InitialStateKey(axes[a].key, &velocity, &index);
    if (axes[a].n > 1) varying.push_back(a);
    state_varies = state_varies || (state && axes[a].n > 1);
  }
  heat_map_ = varying.size() == 2;
  if (heat_map_) {
    map_axes_ = {varying[0], varying[1]};
    bool velocity = false;
    int index = 0;
    const bool roa = InitialStateKey(axes[varying[0]].key, &velocity, &index) &&
                     InitialStateKey(axes[varying[1]].key, &velocity, &index);
    map_prefix_ = roa ? "roa_" : "map_";
    for (const std::string& c : definition.controllers) {
      maps_[c] = std::make_unique<std::ofstream>(dir / (map_prefix_ + c + ".dat"));
      *maps_[c] << "# " << axes[map_axes_.first].key << " " << axes[map_axes_.second].key
                << " log10(d_eps_final) verdict(1 converged, 2 converging, 0 other), law " << c << "\n";
    }
  }
  // Robustness curves when exactly one scenario key varies and the initial state is fixed.
  if (varying.size() == 1 && !state_varies) {
    robustness_axis_ = varying[0];
    robustness_key_ = axes[robustness_axis_].key;
  }
}

void SweepOutput::Add(const std::string& rows) {
  csv_ << rows;
  for (std::size_t start = 0; start < rows.size();) {
    std::size_t end = rows.find('\n', start);
    if (end == std::string::npos) end = rows.size();
    AddLine(rows.substr(start, end - start));
    start = end + 1;
  }
}

void SweepOutput::AddLine(const std::string& line) {
  ++rows_;
  const std::size_t keys = definition_.axes.size();
  const std::vector<std::string> f = SplitCsvLine(line);
  if (f.size() < keys + kColumns - 1) throw std::runtime_error("a sweep row has too few columns: " + line);
  const std::string& law = f[keys + kController];
  converged_ += f[keys + kConverged] == "1";
  converged_by_law_[law] += f[keys + kConverged] == "1";
  reference_failures_ += f[keys + kStatus] == "reference_violates_assumption_1";
  if (f[keys + kStatus] == "invalid_input" && invalid_rows_++ == 0) {
    first_invalid_ = "at";
    for (std::size_t a = 0; a < keys; ++a) first_invalid_ += (a ? ", " : " ") + definition_.axes[a].key + " = " + f[a];
    first_invalid_ += " (" + law + "): " + f.back();
  }
  if (!robustness_key_.empty()) AddRobustness(f);
  if (!heat_map_) return;
  std::ofstream& out = *maps_.at(law);
  const double slow = std::strtod(f[map_axes_.first].c_str(), nullptr);
  const bool invalid = f[keys + kStatus] == "invalid_input";
  const double d = std::strtod(f[keys + kDepsFinal].c_str(), nullptr);
  auto& last = last_slow_[law];
  if (last.first && last.second != slow) out << "\n";
  last = {true, slow};
  const std::string& verdict = f[keys + kVerdict];
  out << f[map_axes_.first] << " " << f[map_axes_.second] << " "
      << (invalid || !std::isfinite(d) ? std::string("NaN")  // an invalid point: a blank cell
                                       : FormatShortest(d > 0.0 ? std::log10(d) : -17.0))
      << " " << (verdict == "converged" ? 1 : verdict == "converging" ? 2 : 0) << "\n";
}

void SweepOutput::AddRobustness(const std::vector<std::string>& f) {
  const std::size_t keys = definition_.axes.size();
  if (f[keys + kStatus] == "invalid_input") return;
  const double value = std::strtod(f[robustness_axis_].c_str(), nullptr);
  Tally& t = robustness_[value][f[keys + kController]];
  const double ultimate = std::strtod(f[keys + kDepsUltimate].c_str(), nullptr);
  t.ultimate = std::max(t.ultimate, ultimate);
  const double initial = std::strtod(f[keys + kDepsInitial].c_str(), nullptr);
  t.tracking += ultimate <= 1e-2 * std::max(1.0, initial) ? 1.0 : 0.0;
  t.runs += 1.0;
}

std::string SweepOutput::Finish(bool render) {
  csv_.close();
  if (!csv_) throw std::runtime_error("writing sweep.csv failed");
  for (auto& [name, out] : maps_) {
    out->close();
    if (!*out) throw std::runtime_error("writing " + map_prefix_ + name + ".dat failed");
  }
  std::string note;
  if (invalid_rows_ > 0) {
    note += "hytrack sweep: " + std::to_string(invalid_rows_) + " of " + std::to_string(rows_) +
            (rows_ == 1 ? " run was" : " runs were") + " refused (status invalid_input, message in sweep.csv); the first " +
            first_invalid_ + "\n";
  }
  const FigureWriter figures(dir_);
  if (heat_map_) {
    const std::pair<std::string, std::string> labels{SweepAxisLabel(definition_.axes[map_axes_.first].key, units_),
                                                     SweepAxisLabel(definition_.axes[map_axes_.second].key, units_)};
    note += figures.WriteHeatMaps(definition_.controllers, map_prefix_, labels, render);
  }
  if (robustness_key_.empty()) return note;
  // value, then per law: d_eps_ultimate (the largest over the value's runs) and the fraction
  // of its runs that track: d_eps_ultimate <= 1 % of max(1, d_eps(0)).
  const std::filesystem::path path = dir_ / ("robustness_" + robustness_key_ + ".dat");
  std::ofstream out(path);
  out << "# " << robustness_key_;
  for (const std::string& c : definition_.controllers) out << " " << c << ":d_eps_ultimate " << c << ":tracking_fraction";
  out << "\n";
  for (const auto& [value, laws] : robustness_) {
    out << FormatShortest(value);
    for (const std::string& c : definition_.controllers) {
      const auto it = laws.find(c);
      if (it == laws.end()) {
        out << " NaN NaN";
        continue;
      }
      const Tally& t = it->second;
      out << " " << FormatShortest(t.ultimate) << " " << FormatShortest(t.tracking / t.runs);
    }
    out << "\n";
  }
  out.close();
  if (!out) throw std::runtime_error("writing " + path.string() + " failed");
  return note + figures.WriteRobustness(robustness_key_, SweepAxisLabel(robustness_key_, units_), definition_.controllers,
                                        render);
}

std::string SweepOutput::FiguresWritten(bool render) const {
  std::string s;
  if (heat_map_) {
    s += render ? " and the heat maps " + map_prefix_ + "*" : " and the heat-map data and scripts " + map_prefix_ + "*";
  }
  if (!robustness_key_.empty()) s += " and the robustness curves robustness_" + robustness_key_ + ".*";
  return s;
}

}  // namespace hytrack::app
