#include "figure_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "atomic_file.h"
#include "csv_line.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::app {
namespace {

// Renders both formats; `outprefix` lets hytrack render to temporary names and rename.
std::string Preamble(const std::string& figure, int width, int height) {
  std::ostringstream s;
  s << "# " << figure << ".gp: written by hytrack; rerun with `gnuplot " << figure << ".gp`.\n"
    << "if (!exists(\"outprefix\")) outprefix = \"\"\n"
    << "set grid\n"
    << "do for [fmt in \"png svg\"] {\n"
    << "  if (fmt eq \"png\") {\n"
    << "    set terminal pngcairo size " << width << "," << height << " enhanced font \",10\"\n"
    << "  } else {\n"
    << "    set terminal svg size " << width << "," << height << " enhanced dynamic\n"
    << "  }\n"
    << "  set output outprefix.\"" << figure << ".\".fmt\n";
  return s.str();
}

// One colour per law in every figure: ColorBrewer's Dark2, readable on white and distinct in
// grey; the reference is black.
const char* const kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"};
// `text` as a gnuplot single-quoted string (a quote inside doubled, gnuplot's escape).
std::string Quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string Colour(std::size_t law) { return std::string("lc rgb '") + kColours[law % 8] + "'"; }
const char* kReferenceStyle = "lc rgb 'black' lw 1.5 dt 2";

// gnuplot holds every point it plots: a long arc is drawn from every n-th row, at most
// kMaxPlottedRows of them (the CSV keeps every row).
constexpr long kMaxPlottedRows = 200000;

// <law>.fig.dat: t, q_1…q_n, v_1…v_n, r_q1…, r_v1… (NaN without a reference), g_N, |x − r|,
// d_ε, V, whitespace-separated, with a blank line (a break in gnuplot's lines) at every jump
// and every n-th row of a long run. Column k of the file is Layout's.
struct Layout {
  int n = 1;
  int t() const { return 1; }
  int q(int i) const { return 2 + i; }
  int v(int i) const { return 2 + n + i; }
  int rq(int i) const { return 2 + 2 * n + i; }
  int rv(int i) const { return 2 + 3 * n + i; }
  int gap() const { return 2 + 4 * n; }
  int euclid() const { return 3 + 4 * n; }
  int d_eps() const { return 4 + 4 * n; }
  int lyapunov() const { return 5 + 4 * n; }
};

void WritePlotData(const std::filesystem::path& dir, const std::string& law, long rows, int n) {
  const std::filesystem::path csv = dir / (law + ".csv");
  std::ifstream in(csv);
  if (!in) throw std::runtime_error("cannot read " + csv.string() + " for the figures");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  std::vector<int> pick = {column("t")};
  for (const char* prefix : {"q", "v", "r_q", "r_v"}) {
    for (int i = 1; i <= n; ++i) pick.push_back(column(prefix + std::to_string(i)));
  }
  for (const char* name : {"g_N", "e_euclid", "d_eps", "V"}) pick.push_back(column(name));
  const int jr = column("j_r"), jx = column("j_x");
  const long stride = std::max(1L, (rows + kMaxPlottedRows - 1) / kMaxPlottedRows);
  // Streamed to a temporary file and renamed: memory stays flat in the horizon.
  const std::filesystem::path path = dir / (law + ".fig.dat");
  std::ofstream out(TemporaryPathFor(path));
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "# t";
  for (const char* prefix : {"q", "v", "r_q", "r_v"}) {
    for (int i = 1; i <= n; ++i) out << " " << prefix << i;
  }
  out << " g_N e_euclid d_eps V\n";
  // <law>.jumps.dat: the rows on either side of every jump, one two-point segment each, drawn
  // as dashed connectors so that a jump, and a narrow peak between two, stays visible.
  const std::filesystem::path jumps_path = dir / (law + ".jumps.dat");
  std::ofstream jumps_out(TemporaryPathFor(jumps_path));
  if (!jumps_out) throw std::runtime_error("cannot write " + jumps_path.string());
  jumps_out << "# the rows before and after each jump, as " << law << ".fig.dat's columns\n";
  const auto write_row = [&pick](std::ostream& o, const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < pick.size(); ++k) {
      o << (k ? " " : "");
      const int c = pick[k];
      const std::string cell = c >= 0 && static_cast<std::size_t>(c) < cells.size() ? cells[static_cast<std::size_t>(c)] : "";
      o << (cell.empty() ? "NaN" : cell);
    }
    o << "\n";
  };
  std::vector<std::string> previous_cells;
  std::string previous_jumps;
  long index = 0;
  bool break_pending = false;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    const std::string jumps = (jr >= 0 ? cells[static_cast<std::size_t>(jr)] : "") + "/" +
                              (jx >= 0 ? cells[static_cast<std::size_t>(jx)] : "");
    const bool jump = index > 0 && jumps != previous_jumps;
    if (jump) {
      write_row(jumps_out, previous_cells);
      write_row(jumps_out, cells);
      jumps_out << "\n";
    }
    previous_cells = cells;
    // Every jump breaks the line; with every row plotted (stride 1) the rows at the jump too.
    const bool keep = (jump && stride == 1) || index % stride == 0;
    break_pending = break_pending || jump;
    previous_jumps = jumps;
    ++index;
    if (!keep) continue;
    if (break_pending) out << "\n";
    break_pending = false;
    write_row(out, cells);
  }
  out.close();
  jumps_out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
  if (!jumps_out) throw std::runtime_error("cannot write " + jumps_path.string());
  CommitTemporary(path);
  CommitTemporary(jumps_path);
}

// "[m]" for a unit, "" without one.
std::string Unit(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }
std::string RateUnit(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "/s]"; }

std::string Data(const std::string& law) { return "'" + law + ".fig.dat'"; }

// The dashed connectors of a law's jumps, in its colour: ", <law>.jumps.dat using 1:COLUMN …"
// (only positive values where `log`).
std::string Jumps(const std::string& law, std::size_t index, int column, bool log = false) {
  const std::string y = log ? "($" + std::to_string(column) + " > 0 ? $" + std::to_string(column) + " : 1/0)"
                            : std::to_string(column);
  return ", \\\n       '" + law + ".jumps.dat' using 1:" + y + " with lines lw 1 dt 2 " + Colour(index) + " notitle";
}

const ControllerRun* FigureTwoRun(const std::vector<ControllerRun>& runs) {
  for (const ControllerRun& r : runs) {
    if (r.spec.name == "dissipative") return &r;
  }
  return runs.empty() ? nullptr : &runs.back();
}

// One log-scale panel of a column of every law's data.
std::string LogPanel(const std::vector<ControllerRun>& runs, int column, const std::string& ylabel) {
  std::ostringstream s;
  s << "  set logscale y\n  set format y '10^{%T}'\n  set xlabel 't [s]'\n  set ylabel " << Quote(ylabel) << "\n  plot ";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    s << (i ? ", \\\n       " : "") << Data(runs[i].spec.name) << " using 1:($" << column << " > 0 ? $" << column
      << " : 1/0) with lines lw 1.5 " << Colour(i) << " title " << Quote(runs[i].spec.name) << " noenhanced"
      << Jumps(runs[i].spec.name, i, column, true);
  }
  s << "\n  unset logscale y\n  set format y\n";
  return s.str();
}

}  // namespace

bool FigureWriter::GnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string FigureWriter::Render(const std::string& figure) const {
  const std::string prefix = ".tmp." + std::to_string(::getpid()) + ".";
  const std::string cmd = "cd '" + dir_.string() + "' && gnuplot -e \"outprefix='" + prefix + "'\" " + figure +
                          ".gp > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    for (const char* fmt : {"png", "svg"}) std::filesystem::remove(dir_ / (prefix + figure + "." + fmt));
    return "gnuplot failed on " + figure + ".gp; its data and script are in " + dir_.string() + "\n";
  }
  for (const char* fmt : {"png", "svg"}) {
    std::filesystem::rename(dir_ / (prefix + figure + "." + fmt), dir_ / (figure + "." + fmt));
  }
  return "";
}

std::string FigureWriter::RenderAll(const std::vector<std::string>& figures, bool render) const {
  if (!render) return "";
  if (!GnuplotAvailable()) {  // probed once per call, not per figure
    return "gnuplot is not installed: figures not rendered (scripts and data are in " + dir_.string() +
           "; apt-get install gnuplot-nox, then run gnuplot on each .gp)\n";
  }
  std::string notes;
  for (const std::string& figure : figures) notes += Render(figure);
  return notes;
}

std::string SweepAxisLabel(const std::string& key, const std::vector<std::string>& units) {
  bool velocity = false;
  int index = 0;
  if (InitialStateKey(key, &velocity, &index)) {
    const std::string unit = index < static_cast<int>(units.size()) ? units[static_cast<std::size_t>(index)] : "";
    return std::string(velocity ? "v_" : "q_") + std::to_string(index + 1) + "(0)" + (velocity ? RateUnit(unit) : Unit(unit));
  }
  auto ends_with = [&](const std::string& tail) {
    return key.size() >= tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(".kp")) return key + " [1/s^2]";
  if (ends_with(".kd")) return key + " [1/s]";
  if (key.find("sample_period") != std::string::npos || key.find("delay") != std::string::npos || key == "t_end") {
    return key + " [s]";
  }
  return key;
}

// gnuplot's viridis: the palette matplotlib made its default for being perceptually uniform
// and readable in grey and by colour-blind readers (8 of its colours, interpolated).
const char* kViridis =
    "  set palette defined (0 '#440154', 1 '#46327e', 2 '#365c8d', 3 '#277f8e', 4 '#1fa187', "
    "5 '#4ac16d', 6 '#a0da39', 7 '#fde725')\n";

std::string FigureWriter::WriteHeatMaps(const std::vector<std::string>& controllers, const std::string& prefix,
                                        const std::pair<std::string, std::string>& labels, bool render) const {
  std::vector<std::string> figures;
  for (const std::string& c : controllers) {
    const std::string figure = prefix + c;
    figures.push_back(figure);
    std::ostringstream s;
    s << Preamble(figure, 820, 680) << "  unset grid\n  set autoscale fix\n"
      << "  set title \"log_{10} d_{/Symbol e}(t_{end}) under law '" << c
      << "'\\ndot: converged, ring: still converging at t_{end}\" font \",10\"\n"
      << "  set xlabel " << Quote(labels.first) << " noenhanced\n  set ylabel " << Quote(labels.second) << " noenhanced\n"
      << "  set cblabel 'log_{10} d_{/Symbol e}(t_{end}); blank: invalid point'\n"
      << kViridis << "  set cbrange [-12:2]  # the same scale for every law\n"
      << "  plot '" << figure << ".dat' using 1:2:3 with image notitle, \\\n"
      << "       '' using 1:($4 == 1 ? $2 : 1/0) with points pt 7 ps 0.35 lc rgb 'white' notitle, \\\n"
      << "       '' using 1:($4 == 2 ? $2 : 1/0) with points pt 6 ps 0.9 lc rgb 'white' notitle\n"
      << "  set output\n}\n";
    WriteFileAtomically(dir_ / (figure + ".gp"), s.str());
  }
  return RenderAll(figures, render);
}

std::string FigureWriter::WriteRobustness(const std::string& key, const std::string& label,
                                          const std::vector<std::string>& controllers, bool render) const {
  const std::string figure = "robustness_" + key;
  std::ostringstream s;
  s << Preamble(figure, 1000, 750) << "  set multiplot layout 2,1 title \"Ultimate d_{/Symbol e} and tracking fraction against "
    << key << "\" noenhanced font \",11\"\n"
    << "  set key top left\n  set autoscale y\n  set logscale y\n  set format y '10^{%T}'\n  unset xlabel\n"
    << "  set ylabel 'd_{/Symbol e} ultimate (max over the last period)'\n  plot ";
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    s << (c ? ", " : "") << "'" << figure << ".dat' using 1:" << 2 + 2 * c << " with linespoints lw 2 " << Colour(c)
      << " title " << Quote(controllers[c]) << " noenhanced";
  }
  s << "\n  unset key\n  unset logscale y\n  set format y '%g'\n  set yrange [-0.05:1.05]\n"
    << "  set xlabel " << Quote(label) << " noenhanced\n"
    << "  set ylabel 'tracking fraction (d_{/Symbol e} ultimate <= 1 % of max(1, d_{/Symbol e}(0)))'\n  plot ";
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    s << (c ? ", " : "") << "'" << figure << ".dat' using 1:" << 3 + 2 * c << " with linespoints lw 2 " << Colour(c)
      << " title " << Quote(controllers[c]) << " noenhanced";
  }
  s << "\n  unset multiplot\n  set output\n}\n";
  WriteFileAtomically(dir_ / (figure + ".gp"), s.str());
  return RenderAll({figure}, render);
}

std::string FigureWriter::Write(const Scenario& scenario, const std::vector<ControllerRun>& runs, bool render) const {
  if (runs.empty()) return "";
  const int n = scenario.num_dofs();
  const Layout c{n};
  for (const ControllerRun& run : runs) WritePlotData(dir_, run.spec.name, run.evaluation.rows, n);
  std::vector<std::string> units;
  for (int i = 0; i < n; ++i) units.push_back(scenario.model->CoordinateUnit(i));
  const bool reference = scenario.has_reference();
  const std::string first = runs.front().spec.name;
  std::vector<std::string> figures;

  // joints: q_i and v_i of every law and the reference, one row of panels per coordinate.
  {
    std::ostringstream s;
    s << Preamble("joints", 1100, std::max(420, 300 * n)) << "  set multiplot layout " << n
      << ",2 title \"Plant coordinates under each law" << (reference ? " and the reference (black, dashed)" : "")
      << "\"\n";
    for (int i = 0; i < n; ++i) {
      const std::string k = std::to_string(i + 1);
      for (int velocity = 0; velocity < 2; ++velocity) {
        if (i == 0 && velocity == 0) {
          s << "  set key top right\n";
        } else {
          s << "  unset key\n";
        }
        s << "  set xlabel " << (i + 1 == n ? "'t [s]'" : "''") << "\n  set ylabel '" << (velocity ? "v_" : "q_") << k
          << (velocity ? RateUnit(units[static_cast<std::size_t>(i)]) : Unit(units[static_cast<std::size_t>(i)])) << "'\n  plot ";
        const int column = velocity ? c.v(i) : c.q(i);
        const int ref_column = velocity ? c.rv(i) : c.rq(i);
        bool any = false;
        if (reference) {
          s << Data(first) << " using 1:" << ref_column << " with lines " << kReferenceStyle << " title 'reference'";
          any = true;
        }
        for (std::size_t r = 0; r < runs.size(); ++r) {
          s << (any ? ", \\\n       " : "") << Data(runs[r].spec.name) << " using 1:" << column << " with lines lw 1.2 "
            << Colour(r) << " title " << Quote(runs[r].spec.name) << " noenhanced" << Jumps(runs[r].spec.name, r, column);
          any = true;
        }
        s << "\n";
      }
    }
    s << "  unset multiplot\n}\n";
    WriteFileAtomically(dir_ / "joints.gp", s.str());
    figures.push_back("joints");
  }
  // gap: g_N of the plant under each law.
  {
    std::ostringstream s;
    s << Preamble("gap", 1000, 450) << "  set title 'Gap g_N(q) of the plant under each law'\n"
      << "  set xlabel 't [s]'\n  set ylabel 'g_N'\n  set key top right\n  plot ";
    for (std::size_t r = 0; r < runs.size(); ++r) {
      s << (r ? ", \\\n       " : "") << Data(runs[r].spec.name) << " using 1:" << c.gap() << " with lines lw 1.2 "
        << Colour(r) << " title " << Quote(runs[r].spec.name) << " noenhanced";
    }
    s << "\n}\n";
    WriteFileAtomically(dir_ / "gap.gp", s.str());
    figures.push_back("gap");
  }
  // The errors mix positions and velocities, as (5) does: their units, when the coordinates share one.
  std::string mixed = " (positions and velocities in the units of the coordinates)";
  if (std::all_of(units.begin(), units.end(), [&](const std::string& u) { return u == units[0]; }) && !units[0].empty()) {
    mixed = " (" + units[0] + " and " + units[0] + "/s" + (n == 1 && scenario.model_type == "plant" ? ", as in (5))" : ")");
  }
  if (reference) {
    std::ostringstream errors, d_eps, lyapunov;
    errors << Preamble("errors", 1000, 450) << "  set title 'Euclidean tracking error |x - r| of each law'\n  set key top right\n"
           << LogPanel(runs, c.euclid(), "|x - r|" + mixed) << "}\n";
    d_eps << Preamble("d_eps_all", 1000, 450) << "  set title 'Tracking error d_{/Symbol e}(r, x) of (5) of each law'\n"
          << "  set key top right\n"
          << LogPanel(runs, c.d_eps(), "d_{/Symbol e}(r, x)" + mixed) << "}\n";
    lyapunov << Preamble("lyapunov", 1000, 450)
             << "  set title \"Theorem 2's V (the evaluation's P) of each law\"\n  set key top right\n"
             << LogPanel(runs, c.lyapunov(), "V") << "}\n";
    WriteFileAtomically(dir_ / "errors.gp", errors.str());
    WriteFileAtomically(dir_ / "d_eps_all.gp", d_eps.str());
    WriteFileAtomically(dir_ / "lyapunov.gp", lyapunov.str());
    figures.insert(figures.end(), {"errors", "d_eps_all", "lyapunov"});
  }

  // The phase planes: v_1 against q_1 with the reference, and the error's, one panel pair per law.
  {
    std::ostringstream s;
    s << Preamble("phase_plane", 1000, 420 * static_cast<int>(runs.size()))
      << "  set multiplot layout " << runs.size() << "," << (reference ? 2 : 1)
      << " title 'Phase plane of coordinate 1" << (reference ? ": plant and reference (left), error e = x - r (right)" : "")
      << "'\n  set key top right\n";
    const std::string u = units[0];
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const std::string src = Data(runs[r].spec.name);
      s << "  set title \"law '" << runs[r].spec.name << "'\" noenhanced\n"
        << "  set xlabel 'q_1" << Unit(u) << "'\n  set ylabel 'v_1" << RateUnit(u) << "'\n  plot ";
      if (reference) s << src << " using " << c.rq(0) << ":" << c.rv(0) << " with lines " << kReferenceStyle << " title 'r', ";
      s << src << " using " << c.q(0) << ":" << c.v(0) << " with lines lw 1.2 " << Colour(r) << " title 'x'\n";
      if (reference) {
        s << "  set xlabel 'e_1 = q_1 - r_{q1}" << Unit(u) << "'\n  set ylabel 'e_2 = v_1 - r_{v1}" << RateUnit(u) << "'\n"
          << "  plot " << src << " using ($" << c.q(0) << " - $" << c.rq(0) << "):($" << c.v(0) << " - $" << c.rv(0)
          << ") with lines lw 1.2 " << Colour(r) << " title 'e'\n";
      }
    }
    s << "  unset multiplot\n  unset title\n}\n";
    WriteFileAtomically(dir_ / "phase_plane.gp", s.str());
    figures.push_back("phase_plane");
  }

  // The paper's Figures 2 and 3 for its 1-DOF plant.
  const ControllerRun* fig2 = FigureTwoRun(runs);
  if (n == 1 && reference && scenario.model_type == "plant" && fig2 != nullptr) {
    const std::string src = Data(fig2->spec.name);
    const std::string title = "law '" + fig2->spec.name + "'";
    const std::size_t index = static_cast<std::size_t>(fig2 - runs.data());
    std::ostringstream s2, s3;
    s2 << Preamble("fig2", 1000, 700) << "  set multiplot layout 2,1 title \"Reference r and plant x under " << title
       << " (Figure 2)\" noenhanced\n  set key top right\n"
       << "  set ylabel 'position [m]'\n  set xlabel 't [s]'\n"
       << "  plot " << src << " using 1:" << c.rq(0) << " with lines lw 2 lc rgb 'black' title 'r_1', " << src << " using 1:"
       << c.q(0) << " with lines lw 1.5 " << Colour(index) << " title 'x_1'" << Jumps(fig2->spec.name, index, c.q(0)) << "\n"
       << "  set ylabel 'velocity [m/s]'\n  set xlabel 't [s]'\n"
       << "  plot " << src << " using 1:" << c.rv(0) << " with lines lw 2 lc rgb 'black' title 'r_2', " << src << " using 1:"
       << c.v(0) << " with lines lw 1.5 " << Colour(index) << " title 'x_2'" << Jumps(fig2->spec.name, index, c.v(0)) << "\n"
       << "  unset multiplot\n}\n";
    const std::string colour = Colour(index);
    s3 << Preamble("fig3", 1000, 700) << "  set multiplot layout 2,1 title \"Tracking errors under " << title
       << " (Figure 3)\" noenhanced\n  set key top right\n  set logscale y\n  set format y '10^{%T}'\n"
       << "  set xlabel 't [s]'\n  set ylabel '|x - r| (m and m/s)'\n"
       << "  plot " << src << " using 1:($" << c.euclid() << " > 0 ? $" << c.euclid() << " : 1/0) with lines lw 1.5 "
       << colour << " title 'a) |x - r|'" << Jumps(fig2->spec.name, index, c.euclid(), true) << "\n"
       << "  set ylabel 'd_{/Symbol e}(r, x) (m and m/s)'\n"
       << "  plot " << src << " using 1:($" << c.d_eps() << " > 0 ? $" << c.d_eps() << " : 1/0) with lines lw 1.5 "
       << colour << " title 'b) d_{/Symbol e}'" << Jumps(fig2->spec.name, index, c.d_eps(), true) << "\n"
       << "  unset multiplot\n  unset logscale y\n  set format y\n}\n";
    WriteFileAtomically(dir_ / "fig2.gp", s2.str());
    WriteFileAtomically(dir_ / "fig3.gp", s3.str());
    figures.insert(figures.begin(), {"fig2", "fig3"});
  }

  // impact_times.csv: one row per impact of either copy, for the event plot, and the pairs.
  std::ostringstream data;
  // matched: 1 when the pair is matched (|mismatch| below half the interval to the neighbouring
  // reference impacts), 0 for a reference impact the plant missed; empty for plant impacts.
  data << "controller_index,controller,copy,t,mismatch,matched\n";
  bool any_mismatch = false;  // a positive |mismatch| for the log panel
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  for (size_t i = 0; i < runs.size(); ++i) {
    const TrackingEvaluation& e = runs[i].evaluation;
    t_lo = std::min(t_lo, runs[i].result.start_time);
    t_hi = std::max(t_hi, runs[i].result.end_time);
    for (const ImpactPair& p : e.impact_pairs) {
      data << i << "," << runs[i].spec.name << ",reference," << p.reference_time << ",";
      if (std::isfinite(p.mismatch)) data << p.mismatch;
      any_mismatch = any_mismatch || (p.matched && std::isfinite(p.mismatch) && p.mismatch != 0.0);
      data << "," << (p.matched ? 1 : 0) << "\n";
    }
    for (double t : e.plant_impacts) data << i << "," << runs[i].spec.name << ",plant," << t << ",,\n";
  }
  WriteFileAtomically(dir_ / "impact_times.csv", data.str());
  std::ostringstream si;
  si << Preamble("impact_times", 1000, reference ? 700 : 400) << "  set datafile separator ','\n"
     << (reference ? "  set multiplot layout 2,1 title 'Impact times of the reference and the plant'\n"
                   : "  set title 'Impact times of the plant'\n")
     << "  set ytics (";
  for (size_t i = 0; i < runs.size(); ++i) si << (i ? ", " : "") << Quote(runs[i].spec.name) << " " << i;
  si << ")\n  set yrange [-0.5:" << runs.size() - 0.5 << "]\n  set xlabel 't [s]'\n  set key below horizontal\n";
  // The horizon as the x range of both panels: with few or no impacts (a short run) gnuplot
  // could not autoscale it, and with no mismatch the log panel gets a fixed range and a note.
  if (t_hi > t_lo) si << "  set xrange [" << FormatShortest(t_lo) << ":" << FormatShortest(t_hi) << "]\n";
  si << "  plot 'impact_times.csv' skip 1 using ((strcol(3) eq 'plant') ? $4 : 1/0):($1 - 0.15) with points pt 7 ps 0.8 lc rgb '#d95f02' title 'plant impacts'";
  if (reference) {
    si << ", \\\n       '' skip 1 using ((strcol(3) eq 'reference') ? $4 : 1/0):($1 + 0.15) with points pt 9 ps 1.2 lc rgb 'black' title 'reference impacts', \\\n"
       << "       '' skip 1 using ((strcol(3) eq 'reference' && strcol(6) eq '0') ? $4 : 1/0):($1) with points pt 2 ps 1.4 lw 2 lc rgb 'red' title 'reference impacts the plant missed'\n"
       << "  set ytics auto\n  set autoscale y\n  set logscale y\n  set format y '10^{%T}'\n"
       << "  set xlabel 'reference impact time [s]'\n  set ylabel '|t_{plant} - t_{ref}| [s], matched pairs'\n";
    if (!any_mismatch) {
      si << "  set yrange [1e-12:1]\n"
         << "  set label 1 'no reference impact has a matched plant impact with a nonzero mismatch' at graph 0.5, 0.5 center\n";
    }
    si << "  plot ";
    for (size_t i = 0; i < runs.size(); ++i) {
      si << (i ? ", \\\n       " : "") << "'impact_times.csv' skip 1 using (($1 == " << i
         << " && strcol(3) eq 'reference' && strcol(6) eq '1') ? $4 : 1/0):(abs($5) > 0 ? abs($5) : 1/0) with linespoints "
         << Colour(i) << " title " << Quote(runs[i].spec.name) << " noenhanced";
    }
    si << "\n  unset multiplot\n  unset logscale y\n  set format y\n  unset label 1\n  set autoscale\n";
  } else {
    si << "\n";
  }
  si << "}\n";
  WriteFileAtomically(dir_ / "impact_times.gp", si.str());
  figures.push_back("impact_times");
  return RenderAll(figures, render);
}

}  // namespace hytrack::app
