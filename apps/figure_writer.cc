#include "figure_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "atomic_file.h"
#include "hytrack/models/validation.h"

namespace hytrack::app {
namespace {

// Renders both formats; `outprefix` lets hytrack render to temporary names and rename.
std::string Preamble(const std::string& figure, int width, int height) {
  std::ostringstream s;
  s << "# " << figure << ".gp: written by hytrack; rerun with `gnuplot " << figure << ".gp`.\n"
    << "if (!exists(\"outprefix\")) outprefix = \"\"\n"
    << "set datafile separator ','\n"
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

// gnuplot holds every point it plots: a long arc is drawn from every n-th row, at most
// kMaxPlottedRows of them (the CSV keeps every row).
constexpr long kMaxPlottedRows = 200000;

std::string Every(const ControllerRun& run) {
  const long stride = (run.evaluation.rows + kMaxPlottedRows - 1) / kMaxPlottedRows;
  return stride > 1 ? " every " + std::to_string(stride) : std::string();
}

const ControllerRun* FigureTwoRun(const std::vector<ControllerRun>& runs) {
  for (const ControllerRun& r : runs) {
    if (r.spec.name == "dissipative") return &r;
  }
  return runs.empty() ? nullptr : &runs.back();
}

}  // namespace

bool FigureWriter::GnuplotAvailable() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

std::string FigureWriter::Render(const std::string& figure) const {
  const std::string prefix = ".tmp." + std::to_string(::getpid()) + ".";
  const std::string cmd = "cd '" + dir_.string() + "' && gnuplot -e \"outprefix='" + prefix +
                          "'\" " + figure + ".gp > /dev/null 2>&1";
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
    return "gnuplot is not installed: figures not rendered (scripts and data are in " +
           dir_.string() + "; apt-get install gnuplot-nox, then run gnuplot on each .gp)\n";
  }
  std::string notes;
  for (const std::string& figure : figures) notes += Render(figure);
  return notes;
}

// An axis label for a sweep key, with its unit where it has one.
std::string AxisLabel(const std::string& key) {
  if (key == "x1_0") return "x_1(0) [m]";
  if (key == "x2_0") return "x_2(0) [m/s]";
  auto ends_with = [&](const std::string& tail) {
    return key.size() >= tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(".kp")) return key + " [1/s^2]";
  if (ends_with(".kd")) return key + " [1/s]";
  if (key.find("sample_period") != std::string::npos || key.find("delay") != std::string::npos) return key + " [s]";
  return key;
}

// gnuplot's viridis: the palette matplotlib made its default for being perceptually uniform
// and readable in grey and by colour-blind readers (8 of its colours, interpolated).
const char* kViridis =
    "  set palette defined (0 '#440154', 1 '#46327e', 2 '#365c8d', 3 '#277f8e', 4 '#1fa187', "
    "5 '#4ac16d', 6 '#a0da39', 7 '#fde725')\n";

std::string FigureWriter::WriteHeatMaps(const std::vector<std::string>& controllers, const std::string& prefix,
                                        const std::pair<std::string, std::string>& keys, bool render,
                                        const std::string& measure) const {
  std::vector<std::string> figures;
  for (const std::string& c : controllers) {
    const std::string figure = prefix + c;
    figures.push_back(figure);
    std::ostringstream s;
    s << Preamble(figure, 820, 680) << "  set datafile separator whitespace\n"
      << "  unset grid\n  set autoscale fix\n"
      << "  set title \"law '" << c << "': log_{10} " << measure << "(t_{end}); dot: converged "
      << "(" << measure << "(t_{end}) <= 10^{-3} max(1, " << measure << "(0))), ring: still converging at t_{end}\" font \",9\"\n"
      << "  set xlabel '" << AxisLabel(keys.first) << "' noenhanced\n  set ylabel '" << AxisLabel(keys.second)
      << "' noenhanced\n"
      << "  set cblabel 'log_{10} " << measure << "(t_{end}); blank: invalid point'\n"
      << kViridis << "  set cbrange [-12:2]  # the same scale for every law\n"
      << "  plot '" << figure << ".dat' using 1:2:3 with image notitle, \\\n"
      << "       '' using 1:($4 == 1 ? $2 : 1/0) with points pt 7 ps 0.35 lc rgb 'white' notitle, \\\n"
      << "       '' using 1:($4 == 2 ? $2 : 1/0) with points pt 6 ps 0.9 lc rgb 'white' notitle\n"
      << "  set output\n}\n";
    WriteFileAtomically(dir_ / (figure + ".gp"), s.str());
  }
  return RenderAll(figures, render);
}

std::string FigureWriter::WriteRobustness(const std::string& key,
                                          const std::vector<std::string>& controllers,
                                          bool render) const {
  const std::string figure = "robustness_" + key;
  std::ostringstream s;
  s << Preamble(figure, 1000, 750) << "  set datafile separator whitespace\n"
    << "  set multiplot layout 2,1 title \"Robustness against " << key << "\" noenhanced font \",11\"\n"
    << "  set autoscale y\n  set logscale y\n  set format y '10^{%T}'\n  unset xlabel\n"
    << "  set ylabel 'd_{/Symbol e} ultimate (max over the last period)'\n  plot ";
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    s << (c ? ", " : "") << "'" << figure << ".dat' using 1:" << 2 + 2 * c
      << " with linespoints lw 2 title '" << controllers[c] << "'";
  }
  s << "\n  unset logscale y\n  set format y '%g'\n  set yrange [-0.05:1.05]\n"
    << "  set xlabel '" << key << "' noenhanced\n"
    << "  set ylabel 'tracking fraction (d_{/Symbol e} ultimate <= 1 % of max(1, d_{/Symbol e}(0)))'\n  plot ";
  for (std::size_t c = 0; c < controllers.size(); ++c) {
    s << (c ? ", " : "") << "'" << figure << ".dat' using 1:" << 3 + 2 * c
      << " with linespoints lw 2 title '" << controllers[c] << "'";
  }
  s << "\n  unset multiplot\n  set output\n}\n";
  WriteFileAtomically(dir_ / (figure + ".gp"), s.str());
  return RenderAll({figure}, render);
}

std::string FigureWriter::Write(const std::vector<ControllerRun>& runs, bool render) const {
  const ControllerRun* fig2 = FigureTwoRun(runs);
  if (fig2 == nullptr) return "";
  // The data source of both figures: the law's CSV without its header, thinned when long.
  const std::string f2 = "'" + fig2->spec.name + ".csv' skip 1" + Every(*fig2);
  const std::string same = "'' skip 1" + Every(*fig2);
  const std::string title = "law '" + fig2->spec.name + "'";

  std::ostringstream s2;
  s2 << Preamble("fig2", 1000, 700)
     << "  set multiplot layout 2,1 title \"Reference r and plant x under " << title << " (Figure 2)\"\n"
     << "  set ylabel 'position [m]'\n  set xlabel 't [s]'\n"
     << "  plot " << f2 << " using 1:4 with lines lw 2 title 'r_1', " << same << " using 1:6 with lines lw 1.5 dt 2 title 'x_1'\n"
     << "  set ylabel 'velocity [m/s]'\n  set xlabel 't [s]'\n"
     << "  plot " << f2 << " using 1:5 with lines lw 2 title 'r_2', " << same << " using 1:7 with lines lw 1.5 dt 2 title 'x_2'\n"
     << "  unset multiplot\n}\n";
  WriteFileAtomically(dir_ / "fig2.gp", s2.str());

  std::ostringstream s3;
  s3 << Preamble("fig3", 1000, 700)
     << "  set multiplot layout 2,1 title \"Tracking errors under " << title << " (Figure 3)\"\n"
     << "  set logscale y\n  set format y '10^{%T}'\n  unset xlabel\n"
     << "  set xlabel 't [s]'\n  set ylabel '|x - r| (m and m/s, as in (5))'\n"
     << "  plot " << f2 << " using 1:($10 > 0 ? $10 : 1/0) with lines lw 1.5 title 'a) |x - r|'\n"
     << "  set ylabel 'd_{/Symbol e}(r, x) (m and m/s)'\n  set xlabel 't [s]'\n"
     << "  plot " << f2 << " using 1:($11 > 0 ? $11 : 1/0) with lines lw 1.5 title 'b) d_{/Symbol e}'\n"
     << "  unset multiplot\n  unset logscale y\n  set format y\n}\n";
  WriteFileAtomically(dir_ / "fig3.gp", s3.str());

  std::ostringstream sa;
  sa << Preamble("d_eps_all", 1000, 500)
     << "  set logscale y\n  set format y '10^{%T}'\n  set xlabel 't [s]'\n"
     << "  set ylabel 'd_{/Symbol e}(r, x) (m and m/s)'\n  set title 'd_{/Symbol e} of every controller'\n"
     << "  plot ";
  for (size_t i = 0; i < runs.size(); ++i) {
    sa << (i ? ", \\\n       " : "") << "'" << runs[i].spec.name << ".csv' skip 1"
       << Every(runs[i]) << " using 1:($11 > 0 ? $11 : 1/0) with lines lw 1.5 title '"
       << runs[i].spec.name << "'";
  }
  sa << "\n  unset logscale y\n  set format y\n}\n";
  WriteFileAtomically(dir_ / "d_eps_all.gp", sa.str());

  // The phase planes: x2 against x1 with the reference, and ė against e, one panel pair per law.
  std::ostringstream sp;
  sp << Preamble("phase_plane", 1000, 420 * static_cast<int>(runs.size()))
     << "  set multiplot layout " << runs.size() << ",2 title 'Phase planes: plant and reference (left), error e = x - r (right)'\n"
     << "  set key top right\n";
  for (const ControllerRun& run : runs) {
    const std::string src = "'" + run.spec.name + ".csv' skip 1" + Every(run);
    sp << "  set title \"law '" << run.spec.name << "'\" noenhanced\n"
       << "  set xlabel 'position x_1, r_1 [m]'\n  set ylabel 'velocity x_2, r_2 [m/s]'\n"
       << "  plot " << src << " using 4:5 with lines lw 2 lc rgb '#999999' title 'r', " << src
       << " using 6:7 with lines lw 1.2 lc rgb '#277f8e' title 'x'\n"
       << "  set xlabel 'e_1 = x_1 - r_1 [m]'\n  set ylabel 'e_2 = x_2 - r_2 [m/s]'\n"
       << "  plot " << src << " using ($6 - $4):($7 - $5) with lines lw 1.2 lc rgb '#440154' title 'e (jumps at impacts)'\n";
  }
  sp << "  unset multiplot\n  unset title\n}\n";
  WriteFileAtomically(dir_ / "phase_plane.gp", sp.str());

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
  si << Preamble("impact_times", 1000, 700)
     << "  set multiplot layout 2,1 title 'Impact times: reference vs plant'\n"
     << "  set ytics (";
  for (size_t i = 0; i < runs.size(); ++i) si << (i ? ", " : "") << "'" << runs[i].spec.name << "' " << i;
  si << ")\n  set yrange [-0.5:" << runs.size() - 0.5 << "]\n  set xlabel 't [s]'\n  set key below horizontal\n";
  // The horizon as the x range of both panels: with few or no impacts (a short run) gnuplot
  // could not autoscale it, and with no mismatch the log panel gets a fixed range and a note.
  if (t_hi > t_lo) si << "  set xrange [" << FormatShortest(t_lo) << ":" << FormatShortest(t_hi) << "]\n";
  si
     << "  plot 'impact_times.csv' skip 1 using ((strcol(3) eq 'reference') ? $4 : 1/0):($1 + 0.15) with points pt 9 ps 1.2 title 'reference impacts', \\\n"
     << "       '' skip 1 using ((strcol(3) eq 'plant') ? $4 : 1/0):($1 - 0.15) with points pt 7 ps 0.8 title 'plant impacts', \\\n"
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
       << " && strcol(3) eq 'reference' && strcol(6) eq '1') ? $4 : 1/0):(abs($5) > 0 ? abs($5) : 1/0) with linespoints title '"
       << runs[i].spec.name << "'";
  }
  si << "\n  unset multiplot\n  unset logscale y\n  set format y\n  unset label 1\n  set autoscale\n}\n";
  WriteFileAtomically(dir_ / "impact_times.gp", si.str());

  return RenderAll({"fig2", "fig3", "d_eps_all", "impact_times", "phase_plane"}, render);
}

}  // namespace hytrack::app
