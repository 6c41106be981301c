#include "mechanical_report.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "figure_writer.h"
#include "interrupt_guard.h"
#include "mat_file_writer.h"
#include "hytrack/controllers/mechanical_switching_law.h"
#include "hytrack/controllers/mechanical_theorem_two.h"
#include "hytrack/models/validation.h"
#include "staged_directory.h"

namespace hytrack::app {
namespace {

using nlohmann::json;

std::string Num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json VectorJson(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

std::string Columns(const std::string& prefix, int n) {
  std::string s;
  for (int i = 1; i <= n; ++i) s += "," + prefix + std::to_string(i);
  return s;
}

// The figures over every law's CSV: joints (the reference once, each law's plant), gap, errors
// (|x − r|), d_eps (d_ε) and, for the laws that have one, V (Theorem 2's Lyapunov function).
void WriteFigures(const std::filesystem::path& dir, int n, const std::vector<std::string>& laws,
                  const std::vector<std::string>& with_v) {
  auto preamble = [](const std::string& figure, int w, int h) {
    std::ostringstream s;
    s << "# " << figure << ".gp: written by hytrack; rerun with `gnuplot " << figure << ".gp`.\n"
      << "if (!exists(\"outprefix\")) outprefix = \"\"\nset datafile separator ','\nset grid\nset key below horizontal\n"
      << "do for [fmt in \"png svg\"] {\n  if (fmt eq \"png\") {\n    set terminal pngcairo size " << w << "," << h
      << " enhanced font \",10\"\n  } else {\n    set terminal svg size " << w << "," << h << " enhanced dynamic\n  }\n"
      << "  set output outprefix.\"" << figure << ".\".fmt\n";
    return s.str();
  };
  const char* colours[] = {"#277f8e", "#fde725", "#440154", "#5ec962", "#3b528b"};
  auto colour = [&](std::size_t k) { return std::string(colours[k % 5]); };
  // Columns: 1 t, 2 j_r, 3 j_x, 4.. r_q, then r_v, q, v, u, lambda, g_N, e_euclid, contact, mode, V, d_eps.
  const int rq = 4, q = 4 + 2 * n, v = 4 + 3 * n, gap = 4 + 5 * n + 1, err = gap + 1, lyapunov = gap + 4, d_eps = gap + 5;
  auto over_laws = [&](const std::vector<std::string>& names, int column, const std::string& what, bool positive) {
    std::ostringstream plot;
    plot << "  plot ";
    for (std::size_t k = 0; k < names.size(); ++k) {
      plot << (k ? ", " : "") << "'" << names[k] << ".csv' skip 1 using 1:";
      if (positive) {
        plot << "($" << column << " > 0 ? $" << column << " : 1/0)";
      } else {
        plot << column;
      }
      plot << " with lines lw 1.5 lc rgb '" << colour(k) << "' title '" << what << ", " << names[k] << "'";
    }
    plot << "\n}\n";
    return plot.str();
  };
  std::ostringstream j;
  j << preamble("joints", 1000, 300 * 2 * n) << "  set multiplot layout " << 2 * n << ",1 title 'Joint coordinates: reference r and plant x'\n";
  for (int i = 0; i < n; ++i) {
    for (int part = 0; part < 2; ++part) {
      const std::string name = (part == 0 ? "q_" : "v_") + std::to_string(i + 1);
      j << "  set xlabel 't [s]'\n  set ylabel '" << name << "'\n  plot '" << laws.front() << ".csv' skip 1 using 1:"
        << rq + part * n + i << " with lines lw 2 lc rgb '#999999' title 'r_{" << (part == 0 ? "q," : "v,") << i + 1 << "}'";
      for (std::size_t k = 0; k < laws.size(); ++k) {
        j << ", '" << laws[k] << ".csv' skip 1 using 1:" << (part == 0 ? q : v) + i << " with lines lw 1.2 lc rgb '" << colour(k)
          << "' title '" << name << ", " << laws[k] << "'";
      }
      j << "\n";
    }
  }
  j << "  unset multiplot\n}\n";
  WriteFileAtomically(dir / "joints.gp", j.str());
  WriteFileAtomically(dir / "gap.gp", preamble("gap", 1000, 450) + "  set xlabel 't [s]'\n  set ylabel 'g_N(x) [m]'\n"
                                          "  set title 'The constraint function of the plant (contact where it stays at 0)'\n" +
                                          over_laws(laws, gap, "g_N(x)", false));
  const std::string log_y = "  set logscale y\n  set format y '10^{%T}'\n  set xlabel 't [s]'\n";
  WriteFileAtomically(dir / "errors.gp", preamble("errors", 1000, 450) + log_y +
                                             "  set ylabel '|x - r| (joint coordinates and velocities)'\n" +
                                             over_laws(laws, err, "|x - r|", true));
  WriteFileAtomically(dir / "d_eps.gp", preamble("d_eps", 1000, 450) + log_y +
                                            "  set ylabel 'd_{/Symbol e}(r, x)'\n  set title 'The distance (5) in n DOF: unchanged by the jumps'\n" +
                                            over_laws(laws, d_eps, "d_{/Symbol e}", true));
  if (!with_v.empty()) {
    WriteFileAtomically(dir / "lyapunov.gp", preamble("lyapunov", 1000, 450) + log_y +
                                                 "  set ylabel 'V'\n  set title \"Theorem 2's V in the law's mode (never rising when the conditions hold)\"\n" +
                                                 over_laws(with_v, lyapunov, "V", true));
  }
}

// Streams a law's rows to <law>.csv as the run goes (memory does not grow with the horizon) and
// keeps the first and the last; SIGINT/SIGTERM stop the run (InterruptGuard).
class CsvRows final : public MechanicalObserver {
 public:
  CsvRows(const std::filesystem::path& file, int n, const MechanicalDistance& distance)
      : file_(file), out_(file), distance_(distance) {
    out_ << "t,j_r,j_x" << Columns("r_q", n) << Columns("r_v", n) << Columns("q", n) << Columns("v", n)
         << Columns("u", n) << ",lambda,g_N,e_euclid,contact,mode,V,d_eps\n";
  }
  void OnSample(const MechanicalSample& x) override {
    out_ << Num(x.t) << "," << x.j_r << "," << x.j_x;
    for (const Eigen::VectorXd* v : {&x.r_q, &x.r_v, &x.x_q, &x.x_v, &x.u}) {
      for (Eigen::Index i = 0; i < v->size(); ++i) out_ << "," << Num((*v)(i));
    }
    out_ << "," << Num(x.lambda) << "," << Num(x.gap) << "," << Num(x.EuclideanError()) << "," << (x.contact ? 1 : 0) << ","
         << x.mode << "," << (std::isnan(x.lyapunov) ? std::string("NaN") : Num(x.lyapunov)) << ","
         << Num(distance_.Distance(x.r_q, x.r_v, x.x_q, x.x_v)) << "\n";
    if (rows_++ == 0) first_ = x;
    last_ = x;
  }
  bool KeepGoing(double) override { return InterruptGuard::Received() == 0 && out_.good(); }
  // Flushes; @throws std::runtime_error when the file could not be written (a full disk).
  void Close() {
    out_.close();
    if (out_.fail()) throw std::runtime_error("cannot write " + file_.string() + ": " + std::strerror(errno));
  }
  const MechanicalSample& first() const { return first_; }
  const MechanicalSample& last() const { return last_; }

 private:
  std::filesystem::path file_;
  std::ofstream out_;
  const MechanicalDistance& distance_;
  long rows_ = 0;
  MechanicalSample first_, last_;
};

std::string LawDescription(const std::string& name) {
  if (name == "pd") return "computed-torque PD: u = M(x)(r'' - Kp e - Kd e') + h(x)";
  if (name == "ideal") return "the mirror law of [11] (eps = 1) through the impact map linearised at q*: law (12) with eps = 1";
  return "law (12) through the impact map linearised at q* (modes a: r, b: G^-1 r, c: G r), computed-torque form";
}

}  // namespace

int RunMechanical(const MechanicalScenario& s, const ReportOptions& options, const std::string& command) {
  std::unique_ptr<StagedDirectory> staged;
  try {
    staged = std::make_unique<StagedDirectory>(options.out);
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  const MechanicalProblem& base = s.problem;
  const int n = base.model->num_dofs();
  const InterruptGuard interrupt;
  const MechanicalDistance distance = DistanceOf(s);
  const std::filesystem::path& dir = staged->path();
  json runs = json::array(), not_run = json::array();
  std::vector<std::string> names, with_v;
  std::ostringstream table;
  int name_width = 12;  // the names column: "dissipative" and a space, wider for longer names
  for (const MechanicalScenario::Law& law : s.laws) name_width = std::max(name_width, static_cast<int>(law.name.size()) + 2);
  int signal = 0;
  std::string early;  // the first law that ended early, and why
  std::string stopped;  // where a signal stopped the laws
  try {
    for (std::size_t k = 0; k < s.laws.size(); ++k) {
      const std::string& name = s.laws[k].name;
      if (signal != 0) {
        not_run.push_back(name);
        continue;
      }
      const MechanicalProblem p = s.ProblemFor(k);
      CsvRows rows(dir / (name + ".csv"), n, distance);
      MechanicalResult r;
      try {
        r = MechanicalSimulator(s.solver).Simulate(p, &rows);
      } catch (const std::invalid_argument& e) {
        std::cerr << "hytrack " << command << ": " << e.what() << "\n";
        return 2;
      }
      rows.Close();
      names.push_back(name);
      if (r.status == SimulationStatus::kInterrupted) {
        signal = InterruptGuard::Received();
        stopped = "at t = " + FormatShortest(r.end_time) + " in law '" + name + "'";
      }
      if (!r.ReachedEnd() && r.status != SimulationStatus::kInterrupted && early.empty()) early = name + " ended early: " + r.message;
      const TrackingEvaluation m = EvaluateImpacts(r, p.t0, p.t_end);
      const double last_mismatch = m.last_matched.empty() ? std::nan("") : m.last_matched.back().mismatch;
      std::ostringstream events;
      events << "t,kind,copy,j_r,j_x,value\n";
      long switches = 0;
      for (const MechanicalEvent& e : r.events) {
        events << Num(e.t) << "," << ToString(e.kind) << "," << ToString(e.copy) << "," << e.j_r << "," << e.j_x << ","
               << Num(e.value) << "\n";
        switches += e.kind == EventKind::kModeSwitch;
      }
      WriteFileAtomically(dir / (name + ".events.csv"), events.str());
      json contact = json::array();
      for (const MechanicalEvent& e : r.events) {
        if (e.kind == EventKind::kStick) contact.push_back({{"start", e.value}, {"end", nullptr}});  // t∞
        if (e.kind == EventKind::kLiftOff && !contact.empty()) contact.back()["end"] = e.t;
      }
      const MechanicalSample& end = rows.last();
      const MechanicalSample& begin = rows.first();
      const double d_initial = distance.Distance(begin.r_q, begin.r_v, begin.x_q, begin.x_v);
      const double d_final = distance.Distance(end.r_q, end.r_v, end.x_q, end.x_v);
      const bool converged = r.ReachedEnd() && !end.contact && d_final <= 1e-3 * std::max(1.0, d_initial);
      json mismatch = json::array();
      for (const ImpactPair& pair : m.impact_pairs) mismatch.push_back(Number(pair.mismatch));
      json run = {{"name", name},
                  {"law", LawDescription(name)},
                  {"status", ToString(r.status)},
                  {"message", r.message},
                  {"end_time", r.end_time},
                  {"converged", converged},
                  {"d_eps_initial", d_initial},
                  {"d_eps_final", d_final},
                  {"e_euclid_final", end.EuclideanError()},
                  {"reference_impacts", m.reference_impacts},
                  {"plant_impacts", m.plant_impacts},
                  {"impacts_at_horizon", {{"reference", m.reference_impacts_at_horizon}, {"plant", m.plant_impacts_at_horizon}}},
                  {"impact_mismatch", mismatch},
                  {"missed_impacts", m.missed_impacts},
                  {"extra_impacts", m.extra_impacts},
                  {"max_impact_mismatch", Number(m.max_matched_mismatch)},
                  {"last_impact_mismatch", Number(last_mismatch)},
                  {"u_requested_max", r.u_requested_max},
                  {"saturated_fraction", r.saturated_fraction},
                  {"mode_switches", switches},
                  {"contact", contact},
                  {"contact_drift", {{"gap", r.contact_gap_drift}, {"normal_velocity", r.contact_velocity_drift}}},
                  {"stats", {{"steps", r.stats.steps}, {"rhs_evals", r.stats.rhs_evals}, {"restarts", r.stats.restarts},
                             {"wall_seconds", r.stats.wall_seconds}}}};
      if (const auto* law = dynamic_cast<const MechanicalSwitchingLaw*>(s.laws[k].law.get())) {
        with_v.push_back(name);
        const MechanicalTheoremTwoReport t = CheckMechanicalTheoremTwo(*law, *p.model);
        run["lyapunov"] = {{"V_initial", Number(begin.lyapunov)}, {"V_final", Number(end.lyapunov)},
                           {"rise_flow", Number(r.lyapunov_rise_flow)}, {"rise_jump", Number(r.lyapunov_rise_jump)}};
        run["theorem_two"] = {{"holds", t.Holds()},
                              {"proven", t.Holds() && t.linearization_exact},
                              {"restitution_matches", t.restitution_matches},
                              {"p_min_eigenvalue", t.p_min_eigenvalue},
                              {"flow_max_eigenvalue", t.flow_max_eigenvalue},
                              {"flow_c_max_eigenvalue", t.flow_c_max_eigenvalue},
                              {"jump_max_ratio", t.jump_max_ratio},
                              {"sampled_jump_rise", t.sampled_jump_rise}};
        run["restitution"] = law->restitution();
      }
      runs.push_back(run);
      table << std::left << std::setw(name_width) << name << std::setw(22) << ToString(r.status) << std::setw(12) << std::setprecision(3)
            << std::scientific << d_final << std::setw(12) << end.EuclideanError() << std::setw(14)
            << (std::to_string(m.reference_impact_count) + "/" + std::to_string(m.plant_impact_count)) << std::setw(14)
            << (std::to_string(m.missed_impacts) + "/" + std::to_string(m.extra_impacts)) << std::setw(16) << last_mismatch
            << std::setw(10) << contact.size() << std::setw(10) << r.stats.steps << std::fixed << std::setprecision(2)
            << 1e3 * r.stats.wall_seconds << "\n";
    }
    json kp = json::array(), kd = json::array();
    for (Eigen::Index i = 0; i < s.kp.rows(); ++i) {
      kp.push_back(VectorJson(s.kp.row(i).transpose()));
      kd.push_back(VectorJson(s.kd.row(i).transpose()));
    }
    const PeriodicReferenceOptions& ro = s.generated->options();
    json scenario = {{"name", s.name},
                     {"model", {{"type", s.model_type}, {"n", n}, {"describe", base.model->Describe()},
                                {"restitution", base.model->restitution()}}},
                     {"reference", {{"q_impact", VectorJson(ro.q_impact)}, {"v_pre", VectorJson(ro.v_pre)},
                                    {"v_post", VectorJson(s.generated->v_post())}, {"period", ro.period},
                                    {"source", base.reference_source == ReferenceSource::kClosedForm ? "analytic" : "integrated"},
                                    {"min_gap", Number(s.generated->min_gap())}}},
                     {"x0", {{"q", VectorJson(base.q0)}, {"v", VectorJson(base.v0)}}},
                     {"t0", base.t0},
                     {"t_end", base.t_end},
                     {"gains", {{"kp", kp}, {"kd", kd}}},
                     {"contact_stabilization", base.contact_stabilization},
                     {"implementation", {{"sample_period", base.implementation.sample_period},
                                         {"delay", base.implementation.delay},
                                         {"u_max", base.implementation.saturated() ? VectorJson(base.implementation.u_max) : json(nullptr)},
                                         {"noise_std", base.implementation.noise_std.size() > 0 ? VectorJson(base.implementation.noise_std) : json::array()},
                                         {"seed", base.implementation.seed}}},
                     {"solver", {{"method", ToString(s.solver.method)}, {"rtol", s.solver.rtol}, {"atol", s.solver.atol},
                                 {"output_dt", s.solver.output_dt}, {"zeno_height", s.solver.zeno_height}}}};
    json summary = {{"schema_version", 1}, {"scenario", scenario}, {"controllers", runs}};
    if (!not_run.empty()) summary["not_run"] = not_run;
    WriteFileAtomically(dir / "summary.json", summary.dump(2) + "\n");
    if (options.mat) MatFileWriter(dir, names).Write(summary.dump(2) + "\n");
    WriteFigures(dir, n, names, with_v);
    std::string note;
    if (options.render && signal == 0) {
      if (!FigureWriter::GnuplotAvailable()) {
        note = "gnuplot is not installed: figures not rendered\n";
      } else {
        std::vector<std::string> figures = {"joints", "gap", "errors", "d_eps"};
        if (!with_v.empty()) figures.push_back("lyapunov");
        for (const std::string& f : figures) {
          const std::string cmd = "cd '" + dir.string() + "' && gnuplot " + f + ".gp > /dev/null 2>&1";
          if (std::system(cmd.c_str()) != 0) note += "gnuplot failed on " + f + ".gp\n";
        }
      }
    }
    staged->Commit();
    std::string files;
    for (const std::string& name : names) files += name + ".csv, " + name + ".events.csv, ";
    std::cout << "Scenario '" << s.name << "': " << base.model->Describe() << ", n = " << n << ", t in [" << base.t0 << ", "
              << base.t_end << "], reference " << (base.reference_source == ReferenceSource::kClosedForm ? "analytic" : "integrated")
              << ", " << ToString(s.solver.method) << "\n\n"
              << std::left << std::setw(name_width) << "controller" << std::setw(22) << "status" << std::setw(12) << "d_eps end"
              << std::setw(12) << "|x-r| end"
              << std::setw(14) << "impacts r/x" << std::setw(14) << "missed/extra" << std::setw(16) << "last mismatch"
              << std::setw(10) << "contacts" << std::setw(10) << "steps" << "wall ms\n"
              << table.str() << "\nwrote " << (staged->target() / "summary.json").string() << ", " << files
              << "and the figures joints, gap, errors, d_eps" << (with_v.empty() ? "" : ", lyapunov") << " in "
              << staged->target().string() << "\n";
    if (!note.empty()) std::cerr << note;
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  if (signal != 0) {
    std::cerr << "hytrack " << command << ": interrupted by " << InterruptGuard::Name(signal) << " " << stopped
              << "; wrote the arcs up to there to " << staged->target().string()
              << (not_run.empty() ? std::string() : " (the laws after it are not run: summary.json's not_run)") << "\n";
    return InterruptGuard::ExitCode(signal);
  }
  if (!early.empty()) {
    std::cerr << "hytrack " << command << ": " << early << " (the arc up to there is written)\n";
    return 3;
  }
  return 0;
}

}  // namespace hytrack::app
