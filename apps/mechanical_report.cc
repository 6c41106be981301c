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

void WriteFigures(const std::filesystem::path& dir, int n) {
  auto preamble = [](const std::string& figure, int w, int h) {
    std::ostringstream s;
    s << "# " << figure << ".gp: written by hytrack; rerun with `gnuplot " << figure << ".gp`.\n"
      << "if (!exists(\"outprefix\")) outprefix = \"\"\nset datafile separator ','\nset grid\nset key below horizontal\n"
      << "do for [fmt in \"png svg\"] {\n  if (fmt eq \"png\") {\n    set terminal pngcairo size " << w << "," << h
      << " enhanced font \",10\"\n  } else {\n    set terminal svg size " << w << "," << h << " enhanced dynamic\n  }\n"
      << "  set output outprefix.\"" << figure << ".\".fmt\n";
    return s.str();
  };
  // Columns: 1 t, 2 j_r, 3 j_x, 4.. r_q, then r_v, q, v, u, lambda, g_N, e_euclid, contact.
  const int rq = 4, q = 4 + 2 * n, v = 4 + 3 * n, gap = 4 + 5 * n + 1, err = gap + 1;
  std::ostringstream j;
  j << preamble("joints", 1000, 300 * 2 * n) << "  set multiplot layout " << 2 * n << ",1 title 'Joint coordinates: reference r and plant x'\n";
  for (int i = 0; i < n; ++i) {
    j << "  set xlabel 't [s]'\n  set ylabel 'q_" << i + 1 << "'\n"
      << "  plot 'pd.csv' skip 1 using 1:" << rq + i << " with lines lw 2 lc rgb '#999999' title 'r_{q," << i + 1
      << "}', '' skip 1 using 1:" << q + i << " with lines lw 1.2 lc rgb '#277f8e' title 'q_" << i + 1 << "'\n";
    j << "  set ylabel 'v_" << i + 1 << "'\n"
      << "  plot 'pd.csv' skip 1 using 1:" << rq + n + i << " with lines lw 2 lc rgb '#999999' title 'r_{v," << i + 1
      << "}', '' skip 1 using 1:" << v + i << " with lines lw 1.2 lc rgb '#277f8e' title 'v_" << i + 1 << "'\n";
  }
  j << "  unset multiplot\n}\n";
  WriteFileAtomically(dir / "joints.gp", j.str());
  std::ostringstream g;
  g << preamble("gap", 1000, 450) << "  set xlabel 't [s]'\n  set ylabel 'g_N(x) [m]'\n"
    << "  set title 'The constraint function of the plant (contact where it stays at 0)'\n"
    << "  plot 'pd.csv' skip 1 using 1:" << gap << " with lines lw 1.5 lc rgb '#440154' title 'g_N(x)'\n}\n";
  WriteFileAtomically(dir / "gap.gp", g.str());
  std::ostringstream e;
  e << preamble("errors", 1000, 450) << "  set logscale y\n  set format y '10^{%T}'\n  set xlabel 't [s]'\n"
    << "  set ylabel '|x - r| (joint coordinates and velocities)'\n"
    << "  plot 'pd.csv' skip 1 using 1:($" << err << " > 0 ? $" << err << " : 1/0) with lines lw 1.5 title '|x - r|'\n}\n";
  WriteFileAtomically(dir / "errors.gp", e.str());
}

// Streams the rows to pd.csv as the run goes (memory does not grow with the horizon) and keeps
// the first and the last; SIGINT/SIGTERM stop the run (InterruptGuard).
class CsvRows final : public MechanicalObserver {
 public:
  CsvRows(const std::filesystem::path& file, int n) : file_(file), out_(file) {
    out_ << "t,j_r,j_x" << Columns("r_q", n) << Columns("r_v", n) << Columns("q", n) << Columns("v", n)
         << Columns("u", n) << ",lambda,g_N,e_euclid,contact\n";
  }
  void OnSample(const MechanicalSample& x) override {
    out_ << Num(x.t) << "," << x.j_r << "," << x.j_x;
    for (const Eigen::VectorXd* v : {&x.r_q, &x.r_v, &x.x_q, &x.x_v, &x.u}) {
      for (Eigen::Index i = 0; i < v->size(); ++i) out_ << "," << Num((*v)(i));
    }
    out_ << "," << Num(x.lambda) << "," << Num(x.gap) << "," << Num(x.EuclideanError()) << "," << (x.contact ? 1 : 0) << "\n";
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
  long rows_ = 0;
  MechanicalSample first_, last_;
};

}  // namespace

int RunMechanical(const MechanicalScenario& s, const ReportOptions& options, const std::string& command) {
  std::unique_ptr<StagedDirectory> staged;
  try {
    staged = std::make_unique<StagedDirectory>(options.out);
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  const MechanicalProblem& p = s.problem;
  const int n = p.model->num_dofs();
  MechanicalResult r;
  const InterruptGuard interrupt;
  CsvRows rows(staged->path() / "pd.csv", n);
  try {
    r = MechanicalSimulator(s.solver).Simulate(p, &rows);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 2;
  }
  const int signal = r.status == SimulationStatus::kInterrupted ? InterruptGuard::Received() : 0;
  const TrackingEvaluation m = EvaluateImpacts(r, p.t0, p.t_end);
  const double last_mismatch = m.last_matched.empty() ? std::nan("") : m.last_matched.back().mismatch;
  const std::filesystem::path& dir = staged->path();
  try {
    rows.Close();
    std::ostringstream events;
    events << "t,kind,copy,j_r,j_x,value\n";
    for (const MechanicalEvent& e : r.events) {
      events << Num(e.t) << "," << ToString(e.kind) << "," << ToString(e.copy) << "," << e.j_r << "," << e.j_x << ","
             << Num(e.value) << "\n";
    }
    WriteFileAtomically(dir / "pd.events.csv", events.str());
    json contact = json::array();
    for (const MechanicalEvent& e : r.events) {
      if (e.kind == EventKind::kStick) contact.push_back({{"start", e.t}, {"end", nullptr}});
      if (e.kind == EventKind::kLiftOff && !contact.empty()) contact.back()["end"] = e.t;
    }
    const MechanicalSample& end = rows.last();
    const MechanicalSample& begin = rows.first();
    const MechanicalDistance distance = DistanceOf(s);
    const double d_initial = distance.Distance(begin.r_q, begin.r_v, begin.x_q, begin.x_v);
    const double d_final = distance.Distance(end.r_q, end.r_v, end.x_q, end.x_v);
    const bool converged = r.ReachedEnd() && !end.contact && d_final <= 1e-3 * std::max(1.0, d_initial);
    json mismatch = json::array();
    for (const ImpactPair& pair : m.impact_pairs) mismatch.push_back(Number(pair.mismatch));
    json run = {{"name", "pd"},
                {"law", "computed-torque PD: u = M(x)(r'' - Kp e - Kd e') + h(x)"},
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
                {"contact", contact},
                {"contact_drift", {{"gap", r.contact_gap_drift}, {"normal_velocity", r.contact_velocity_drift}}},
                {"stats", {{"steps", r.stats.steps}, {"rhs_evals", r.stats.rhs_evals}, {"restarts", r.stats.restarts},
                           {"wall_seconds", r.stats.wall_seconds}}}};
    json kp = json::array(), kd = json::array();
    for (Eigen::Index i = 0; i < s.kp.rows(); ++i) {
      kp.push_back(VectorJson(s.kp.row(i).transpose()));
      kd.push_back(VectorJson(s.kd.row(i).transpose()));
    }
    const PeriodicReferenceOptions& ro = p.reference->options();
    json scenario = {{"name", s.name},
                     {"model", {{"type", s.model_type}, {"n", n}, {"describe", p.model->Describe()},
                                {"restitution", p.model->restitution()}}},
                     {"reference", {{"q_impact", VectorJson(ro.q_impact)}, {"v_pre", VectorJson(ro.v_pre)},
                                    {"v_post", VectorJson(p.reference->v_post())}, {"period", ro.period},
                                    {"source", p.reference_source == ReferenceSource::kClosedForm ? "analytic" : "integrated"},
                                    {"min_gap", Number(p.reference->min_gap())}}},
                     {"x0", {{"q", VectorJson(p.q0)}, {"v", VectorJson(p.v0)}}},
                     {"t0", p.t0},
                     {"t_end", p.t_end},
                     {"gains", {{"kp", kp}, {"kd", kd}}},
                     {"contact_stabilization", p.contact_stabilization},
                     {"implementation", {{"sample_period", p.implementation.sample_period},
                                         {"delay", p.implementation.delay},
                                         {"u_max", p.implementation.saturated() ? VectorJson(p.implementation.u_max) : json(nullptr)},
                                         {"noise_std", p.implementation.noise_std.size() > 0 ? VectorJson(p.implementation.noise_std) : json::array()},
                                         {"seed", p.implementation.seed}}},
                     {"solver", {{"method", ToString(s.solver.method)}, {"rtol", s.solver.rtol}, {"atol", s.solver.atol},
                                 {"output_dt", s.solver.output_dt}, {"zeno_height", s.solver.zeno_height}}}};
    const json summary = {{"schema_version", 1}, {"scenario", scenario}, {"controllers", json::array({run})}};
    WriteFileAtomically(dir / "summary.json", summary.dump(2) + "\n");
    if (options.mat) MatFileWriter(dir, {"pd"}).Write(summary.dump(2) + "\n");
    WriteFigures(dir, n);
    std::string note;
    if (options.render) {
      if (!FigureWriter::GnuplotAvailable()) {
        note = "gnuplot is not installed: figures not rendered\n";
      } else {
        for (const char* f : {"joints", "gap", "errors"}) {
          const std::string cmd = "cd '" + dir.string() + "' && gnuplot " + f + ".gp > /dev/null 2>&1";
          if (std::system(cmd.c_str()) != 0) note += std::string("gnuplot failed on ") + f + ".gp\n";
        }
      }
    }
    staged->Commit();
    std::cout << "Scenario '" << s.name << "': " << p.model->Describe() << ", n = " << n << ", t in [" << p.t0 << ", "
              << p.t_end << "], reference " << (p.reference_source == ReferenceSource::kClosedForm ? "analytic" : "integrated")
              << ", " << ToString(s.solver.method) << "\n\n"
              << std::left << std::setw(12) << "controller" << std::setw(22) << "status" << std::setw(12) << "d_eps end"
              << std::setw(12) << "|x-r| end"
              << std::setw(14) << "impacts r/x" << std::setw(14) << "missed/extra" << std::setw(16) << "last mismatch"
              << std::setw(10) << "contacts" << std::setw(10) << "steps" << "wall ms\n";
    std::ostringstream row;
    row << std::left << std::setw(12) << "pd" << std::setw(22) << ToString(r.status) << std::setw(12)
        << std::setprecision(3) << std::scientific << d_final << std::setw(12) << end.EuclideanError() << std::setw(14)
        << (std::to_string(m.reference_impact_count) + "/" + std::to_string(m.plant_impact_count)) << std::setw(14)
        << (std::to_string(m.missed_impacts) + "/" + std::to_string(m.extra_impacts)) << std::setw(16) << last_mismatch << std::setw(10)
        << contact.size() << std::setw(10) << r.stats.steps << std::fixed << std::setprecision(2) << 1e3 * r.stats.wall_seconds
        << "\n";
    std::cout << row.str() << "\nwrote " << (staged->target() / "summary.json").string() << ", pd.csv, pd.events.csv and the figures joints, gap, errors in "
              << staged->target().string() << "\n";
    if (!note.empty()) std::cerr << note;
  } catch (const std::exception& e) {
    std::cerr << "hytrack " << command << ": " << e.what() << "\n";
    return 4;
  }
  if (signal != 0) {
    std::cerr << "hytrack " << command << ": interrupted by " << InterruptGuard::Name(signal) << " at t = "
              << FormatShortest(r.end_time) << "; wrote the arc up to there to " << staged->target().string() << "\n";
    return InterruptGuard::ExitCode(signal);
  }
  if (!r.ReachedEnd()) {
    std::cerr << "hytrack " << command << ": pd ended early: " << r.message << " (the arc up to there is written)\n";
    return 3;
  }
  return 0;
}

}  // namespace hytrack::app
