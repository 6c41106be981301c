#include "sweep_output.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "figure_writer.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/mechanical_sweep.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::app {
namespace {

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
  return f;
}

}  // namespace

std::string SweepOutput::Header(const SweepDefinition& d) {
  if (d.kind == "n-dof") return MechanicalSweepCsvHeader(d.axes);
  SweepOptions options;
  options.axes = d.axes;
  return SweepCsvHeader(SweepGrid(options, State(0.0, 0.0)));  // x1_0 and x2_0 are axes
}

SweepOutput::SweepOutput(const std::filesystem::path& dir, const SweepDefinition& definition, bool figures)
    : definition_(definition), dir_(dir), ndof_(definition.kind == "n-dof"), csv_(dir / "sweep.csv") {
  if (!csv_) throw std::runtime_error("cannot write " + (dir / "sweep.csv").string());
  csv_ << Header(definition);
  if (!figures) return;
  const std::vector<SweepAxis>& axes = definition.axes;
  // A heat map when exactly two axes have more than one value: over the initial state
  // (roa_<law>, the region of attraction) or over any two keys (map_<law>, e.g. a gain sweep).
  std::vector<std::size_t> varying;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (axes[a].n > 1) varying.push_back(a);
  }
  heat_map_ = varying.size() == 2;
  if (heat_map_) {
    map_axes_ = {varying[0], varying[1]};
    map_prefix_ = !ndof_ && varying[0] == 0 && varying[1] == 1 ? "roa_" : "map_";
    for (const std::string& c : definition.controllers) {
      maps_[c] = std::make_unique<std::ofstream>(dir / (map_prefix_ + c + ".dat"));
      std::ofstream& out = *maps_[c];
      out << "# " << axes[map_axes_.first].key << " " << axes[map_axes_.second].key;
      if (ndof_) {
        out << " log10(d_eps(t_end)) verdict(1 converged, 0 other)\n";
      } else {
        out << " log10(d_eps_final) verdict(1 converged, 2 converging, 0 other), law " << c << "\n";
      }
    }
  }
  // 1-DOF robustness curves when exactly one --set key varies and the initial state is fixed.
  if (ndof_) return;
  int keys = 0;
  for (std::size_t a = 2; a < axes.size(); ++a) {
    if (axes[a].n > 1) {
      ++keys;
      robustness_axis_ = a;
    }
  }
  if (axes[0].n == 1 && axes[1].n == 1 && keys == 1) robustness_key_ = axes[robustness_axis_].key;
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
  const std::vector<std::string> f = Cells(line);
  if (f.size() <= keys + 3) throw std::runtime_error("a sweep row has too few columns: " + line);
  // <axis values>,controller,status,converged,d_eps_final,...
  converged_ += f[keys + 2] == "1";
  converged_by_law_[f[keys]] += f[keys + 2] == "1";
  reference_failures_ += f[keys + 1] == "reference_violates_assumption_1";
  if (!robustness_key_.empty()) AddRobustness(f);
  if (!heat_map_) return;
  const std::string& law = f[keys];
  std::ofstream& out = *maps_.at(law);
  const double slow = std::strtod(f[map_axes_.first].c_str(), nullptr);
  const double d = std::strtod(f[keys + 3].c_str(), nullptr);
  auto& last = last_slow_[law];
  if (last.first && last.second != slow) out << "\n";
  last = {true, slow};
  out << f[map_axes_.first] << " " << f[map_axes_.second] << " ";
  if (ndof_) {
    out << (std::isnan(d) ? std::string("NaN")  // an invalid point: a blank cell
                          : FormatShortest(d > 0.0 ? std::log10(d) : -17.0))
        << " " << (f[keys + 2] == "1" ? 1 : 0) << "\n";
    return;
  }
  const std::string& verdict = f.at(keys + 16);
  out << (d > 0.0 ? std::log10(d) : -17.0) << " "
      << (verdict == "converged" ? 1 : verdict == "converging" ? 2 : 0) << "\n";
}

void SweepOutput::AddRobustness(const std::vector<std::string>& f) {
  const std::size_t keys = definition_.axes.size();
  if (f.size() < keys + 14 || f[keys + 1] == "invalid_input") return;
  const double value = std::strtod(f[robustness_axis_].c_str(), nullptr);
  Tally& t = robustness_[value][f[keys]];
  const double ultimate = std::strtod(f[keys + 13].c_str(), nullptr);  // d_eps_ultimate
  t.ultimate = std::max(t.ultimate, ultimate);
  const double initial = std::strtod(f[keys + 6].c_str(), nullptr);  // d_eps_initial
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
  const FigureWriter figures(dir_);
  if (heat_map_) {
    const std::pair<std::string, std::string> keys{definition_.axes[map_axes_.first].key,
                                                   definition_.axes[map_axes_.second].key};
    note += ndof_ ? figures.WriteHeatMaps(definition_.controllers, "map_", keys, render, "d_{/Symbol e}")
                  : figures.WriteHeatMaps(definition_.controllers, map_prefix_, keys, render);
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
  return note + figures.WriteRobustness(robustness_key_, definition_.controllers, render);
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
