#include "comparison_report.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/models/urdf_arm.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/hybrid_arc.h"

namespace hytrack::app {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json VectorJson(const Eigen::VectorXd& x) {
  json j = json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) j.push_back(Number(x(i)));
  return j;
}

json MatrixJson(const Eigen::MatrixXd& m) {
  json j = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) j.push_back(VectorJson(m.row(i).transpose()));
  return j;
}

std::string Format(const char* fmt, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// Appends the shortest text that reads back as `v` exactly (std::to_chars: round-trip, and
// several times faster than printf's %.17g, which matters at 10^6 rows).
void Append(std::string* out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, ec == std::errc() ? end : buf);
}

void Append(std::string* out, int v) {
  char buf[16];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, ec == std::errc() ? end : buf);
}

void AppendVector(std::string* out, const Eigen::VectorXd& x) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    *out += ',';
    Append(out, x(i));
  }
}

void Names(std::string* out, const char* prefix, int n, const char* suffix) {
  for (int i = 1; i <= n; ++i) *out += std::string(",") + prefix + std::to_string(i) + suffix;
}

}  // namespace

ArcLayout ArcLayout::Of(const Scenario& scenario) {
  return ArcLayout{scenario.num_dofs(), scenario.model->num_inputs(), scenario.has_reference()};
}

std::string ArcCsvHeader(const ArcLayout& l) {
  std::string h = "t";
  if (l.reference) h += ",j_r";
  h += ",j_x";
  if (l.reference) {
    Names(&h, "r_q", l.n, "");
    Names(&h, "r_v", l.n, "");
  }
  Names(&h, "q", l.n, "");
  Names(&h, "v", l.n, "");
  Names(&h, "u", l.m, "");
  h += ",lambda,g_N,contact,mode";
  if (l.reference) h += ",e_euclid,d_eps,V";
  return h;
}

std::string EventCsvHeader(const ArcLayout& l) {
  std::string h = "t,kind,copy";
  if (l.reference) h += ",j_r";
  h += ",j_x,mode_before,mode_after";
  for (const char* when : {"_pre", "_post"}) {
    if (l.reference) {
      Names(&h, "r_q", l.n, when);
      Names(&h, "r_v", l.n, when);
    }
    Names(&h, "q", l.n, when);
    Names(&h, "v", l.n, when);
  }
  return h + ",value,reason";
}

std::string ArcCsvRow(const ArcSample& s, const RowMeasures& m, const ArcLayout& l) {
  std::string line;
  line.reserve(256);
  Append(&line, s.t);
  if (l.reference) {
    line += ',';
    Append(&line, s.j_r);
  }
  line += ',';
  Append(&line, s.j_x);
  if (l.reference) {
    AppendVector(&line, s.r_q);
    AppendVector(&line, s.r_v);
  }
  AppendVector(&line, s.q);
  AppendVector(&line, s.v);
  AppendVector(&line, s.u);
  for (double v : {s.lambda, s.gap}) {
    line += ',';
    Append(&line, v);
  }
  line += s.contact ? ",1" : ",0";
  // mode: the law's mode index, or "m+|m-" on a sliding motion (e.g. 0|2: between cases a and c).
  line += ',';
  Append(&line, s.mode);
  if (s.sliding()) {
    line += '|';
    Append(&line, s.sliding_mode);
  }
  if (l.reference) {
    for (double v : {m.euclidean, m.d_eps, m.lyapunov}) {
      line += ',';
      Append(&line, v);
    }
  }
  line += '\n';
  return line;
}

std::string EventCsvRow(const HybridEvent& e, const ArcLayout& l) {
  std::string line = FormatShortest(e.t) + "," + ToString(e.kind) + "," + ToString(e.copy);
  if (l.reference) line += "," + std::to_string(e.j_r);
  line += "," + std::to_string(e.j_x) + "," + std::to_string(e.mode_before) + "," + std::to_string(e.mode_after);
  for (const ExtendedState* x : {&e.pre, &e.post}) {
    if (l.reference) {
      AppendVector(&line, x->r_q);
      AppendVector(&line, x->r_v);
    }
    AppendVector(&line, x->q);
    AppendVector(&line, x->v);
  }
  line += ',';
  Append(&line, e.value);
  return line + "," + e.sliding.reason + "\n";
}

json ScenarioJson(const Scenario& s) {
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["source"] = s.source;
  const MechanicalModel& model = *s.model;
  json units = json::array();
  for (int i = 0; i < model.num_dofs(); ++i) units.push_back(model.CoordinateUnit(i));
  j["model"] = {{"type", s.model_type},
                {"n", model.num_dofs()},
                {"inputs", model.num_inputs()},
                {"restitution", model.restitution()},
                {"describe", model.Describe()},
                {"units", units}};
  if (const auto* urdf = dynamic_cast<const UrdfArm*>(&model)) {
    // What reconstructs the arm: the file and the keys of its scenario section.
    const UrdfArmOptions& o = urdf->options();
    j["model"]["urdf"] = {{"file", std::filesystem::absolute(o.path).lexically_normal().string()},
                          {"robot", urdf->robot()},
                          {"base_link", o.base_link},
                          {"tip_link", o.tip_link},
                          {"constraint_link", o.constraint_link.empty() ? o.tip_link : o.constraint_link},
                          {"axis", std::string(1, "xyz"[o.axis])},
                          {"offset", o.offset},
                          {"gravity", {o.gravity.x(), o.gravity.y(), o.gravity.z()}},
                          {"joints", urdf->JointNames()}};
  }
  if (s.reference) {
    j["reference"] = {{"source", ToString(s.reference_source)},
                      {"describe", s.reference->Describe()},
                      {"q_impact", VectorJson(s.q_impact)},
                      {"r0", s.r_q0.size() > 0 ? json{{"q", VectorJson(s.r_q0)}, {"v", VectorJson(s.r_v0)}} : json(nullptr)}};
    if (s.generated) {
      const PeriodicReferenceOptions& o = s.generated->options();
      j["reference"]["generated"] = {{"q_impact", VectorJson(o.q_impact)}, {"v_pre", VectorJson(o.v_pre)}, {"period", o.period}};
    }
  } else {
    j["reference"] = nullptr;
  }
  if (s.bouncing_ball) {
    j["bouncing_ball"] = {{"G", s.bouncing_ball->gravity},
                          {"epsilon", s.bouncing_ball->restitution},
                          {"v", s.bouncing_ball->launch_speed}};
  }
  j["x0"] = {{"q", VectorJson(s.q0)}, {"v", VectorJson(s.v0)}};
  j["t0"] = s.t0;
  j["t_end"] = s.t_end;
  j["dt"] = s.solver.output_dt;
  j["contact_stabilization"] = s.contact_stabilization;
  j["solver"] = {{"method", ToString(s.solver.method)},
                 {"rtol", s.solver.rtol},
                 {"atol", s.solver.atol},
                 {"max_step", s.solver.max_step},
                 {"min_step", s.solver.min_step},
                 {"max_steps", s.solver.max_steps},
                 {"max_events", s.solver.max_events},
                 {"zeno_height", s.solver.zeno_height},
                 {"chattering_switches", s.solver.chattering_switches},
                 {"chattering_window", s.solver.chattering_window},
                 {"switching", ToString(s.solver.switching)},
                 {"smoothing_width", s.solver.smoothing_width},
                 {"sliding_stabilization", s.solver.sliding_stabilization},
                 {"certify_roots", s.solver.certify_roots}};
  json controllers = json::array();
  for (const ControllerSpec& c : s.controllers) {
    const ImplementationOptions& im = c.implementation;
    const std::shared_ptr<const TrackingLaw> law = MakeLaw(c, s.SetupFor(c));
    controllers.push_back({{"name", c.name},
                           {"implementation",
                            {{"sample_period", im.sample_period},
                             {"delay", im.delay},
                             {"u_max", im.saturated() ? VectorJson(im.u_max) : json(nullptr)},
                             {"noise_std", im.noise_std.size() > 0 ? VectorJson(im.noise_std) : json(nullptr)},
                             {"seed", im.seed}}},
                           {"kp", MatrixJson(c.gains.kp)},
                           {"kd", MatrixJson(c.gains.kd)},
                           {"P", MatrixJson(c.gains.P)},
                           {"epsilon", law ? Number(law->Restitution()) : json(nullptr)}});
  }
  j["controllers"] = controllers;
  j["evaluation_P"] = MatrixJson(s.evaluation_P);
  j["horizon_tolerance"] = s.horizon_tolerance;
  return j;
}

json ControllerJson(const Scenario& scenario, const ControllerRun& run) {
  const SimulationResult& r = run.result;
  const TrackingEvaluation& e = run.evaluation;
  json j;
  j["name"] = run.spec.name;
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["end_time"] = r.end_time;
  j["converged"] = e.converged;
  j["verdict"] = e.verdict;
  j["time_to_converge"] = Number(e.time_to_converge);
  j["narrative"] = e.Narrative(r);
  j["d_eps_initial"] = Number(e.d_eps_initial);
  j["d_eps_final"] = Number(e.d_eps_final);
  j["d_eps_ultimate"] = Number(e.d_eps_ultimate);
  j["observed_rate"] = Number(e.observed_rate);
  j["e_euclid_initial"] = Number(e.e_euclid_initial);
  j["e_euclid_final"] = Number(e.e_euclid_final);
  j["reference_impacts"] = e.reference_impacts;
  j["plant_impacts"] = e.plant_impacts;
  j["reference_impact_count"] = e.reference_impact_count;
  j["plant_impact_count"] = e.plant_impact_count;
  j["impacts_at_horizon"] = {{"reference", e.reference_impacts_at_horizon}, {"plant", e.plant_impacts_at_horizon}};
  json mismatch = json::array();
  for (const ImpactPair& p : e.impact_pairs) mismatch.push_back(Number(p.mismatch));
  j["impact_mismatch"] = mismatch;
  j["missed_impacts"] = e.missed_impacts;
  j["extra_impacts"] = e.extra_impacts;
  j["max_impact_mismatch"] = Number(e.max_matched_mismatch);
  j["last_impact_mismatch"] = e.last_matched.empty() ? json(nullptr) : Number(e.last_matched.back().mismatch);
  // Persistent contact: the intervals (start: t∞ after accumulated impacts) and the constraint's
  // drift over them.
  json intervals = json::array();
  for (const StickingInterval& c : e.sticking) {
    intervals.push_back({{"start", c.start}, {"end", c.open() ? json(nullptr) : json(c.end)}});
  }
  j["contact"] = {{"count", e.sticking_count},
                  {"intervals", intervals},
                  {"at_end", e.StuckAtEnd()},
                  {"gap_drift", r.contact_gap_drift},
                  {"velocity_drift", r.contact_velocity_drift}};
  // Sliding motions with Filippov's quantities at their start and end (the event log's).
  json sliding = json::array();
  for (const SlidingInterval& i : e.sliding) {
    auto at = [](double t, const SlidingInfo& si) {
      return json{{"t", t}, {"alpha", Number(si.alpha)}, {"rate_positive", si.rate_positive}, {"rate_negative", si.rate_negative}};
    };
    json exit = nullptr;
    if (!i.open()) {
      exit = at(i.end, i.exit);
      exit["reason"] = i.exit.reason;
    }
    sliding.push_back({{"start", i.start},
                       {"end", i.open() ? json(nullptr) : json(i.end)},
                       {"modes", {i.mode_positive, i.mode_negative}},
                       {"surface", i.function},
                       {"entry", at(i.start, i.entry)},
                       {"exit", exit}});
  }
  j["sliding"] = {{"count", e.sliding_count}, {"time", e.sliding_time}, {"intervals", sliding}};
  // Theorem 2's V (the evaluation's yardstick) along the run: its largest relative rises.
  j["lyapunov"] = {{"max_rise",
                    {{"flow", Number(e.lyapunov_max_rise_flow)},
                     {"jump", Number(e.lyapunov_max_rise_jump)},
                     {"sliding", Number(e.lyapunov_max_rise_sliding)}}}};
  const std::optional<TheoremTwoReport> theorem = TheoremTwoConditions(scenario, run.spec);
  j["theorem_two"] = !theorem ? json(nullptr)
                              : json{{"holds", theorem->Holds()},
                                     {"p_min_eigenvalue", theorem->p_min_eigenvalue},
                                     {"flow_max_eigenvalue", theorem->flow_max_eigenvalue},
                                     {"flow_c_max_eigenvalue", theorem->flow_c_max_eigenvalue},
                                     {"jump_max_ratio", theorem->jump_max_ratio},
                                     {"restitution_matches", theorem->restitution_matches},
                                     {"linearization_exact", theorem->linearization_exact}};
  j["mode_switches"] = r.mode_switches;
  j["reference_impact_drift"] = r.reference_impact_drift >= 0.0 ? json(r.reference_impact_drift) : json(nullptr);
  j["u_requested_max"] = r.u_requested_max;
  j["saturated_fraction"] = r.saturated_fraction;
  // The lists above keep their first list_cap entries; the counts are exact.
  j["list_cap"] = e.list_cap;
  j["omitted"] = {{"reference_impacts", e.reference_impact_count - static_cast<long>(e.reference_impacts.size())},
                  {"plant_impacts", e.plant_impact_count - static_cast<long>(e.plant_impacts.size())},
                  {"impact_mismatch", e.reference_impact_count - static_cast<long>(e.impact_pairs.size())},
                  {"contact", e.sticking_count - static_cast<long>(e.sticking.size())},
                  {"sliding", e.sliding_count - static_cast<long>(e.sliding.size())}};
  j["stats"] = {{"steps", r.stats.steps},
                {"rhs_evals", r.stats.rhs_evals},
                {"root_evals", r.stats.root_evals},
                {"restarts", r.stats.restarts},
                {"certified_roots", r.stats.certified_roots},
                {"sampled_steps", r.stats.sampled_steps},
                {"wall_seconds", r.stats.wall_seconds}};
  return j;
}

json SummaryJson(const Scenario& scenario, const std::vector<ControllerRun>& runs) {
  json j;
  j["schema_version"] = kSchemaVersion;
  j["scenario"] = ScenarioJson(scenario);
  json controllers = json::array();
  for (const ControllerRun& run : runs) controllers.push_back(ControllerJson(scenario, run));
  j["controllers"] = controllers;
  return j;
}

std::string ScenarioLine(const Scenario& s) {
  std::ostringstream line;
  auto vector = [](const Eigen::VectorXd& x) {
    std::string t = "(";
    for (Eigen::Index i = 0; i < x.size(); ++i) t += (i ? ", " : "") + FormatShortest(x(i));
    return t + ")";
  };
  line << "Scenario '" << s.name << "': " << s.model->Describe() << ", t in [" << s.t0 << ", " << s.t_end << "], ";
  if (s.num_dofs() == 1) {
    line << "x(0) = (" << s.q0(0) << ", " << s.v0(0) << ")";
  } else {
    line << "q(0) = " << vector(s.q0) << ", v(0) = " << vector(s.v0);
  }
  line << ", " << (s.reference ? "reference " + ToString(s.reference_source) : std::string("no reference")) << ", "
       << ToString(s.solver.method) << " rtol = " << s.solver.rtol << ", atol = " << s.solver.atol;
  return line.str();
}

std::string ComparisonTable(const std::vector<ControllerRun>& runs) {
  std::ostringstream s;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-5s %-10s %-8s %-12s %-13s %-28s %-15s %-14s %-21s %7s %9s\n", "law", "conv",
                "d_eps end", "rate/s", "impacts r/x", "missed/extra", "last mismatches [s]", "contact", "sliding n/s",
                "V max rise flow/jump", "steps", "wall ms");
  s << line;
  for (const ControllerRun& run : runs) {
    const TrackingEvaluation& e = run.evaluation;
    std::string last;
    for (const ImpactPair& p : e.last_matched) last += (last.empty() ? "" : " ") + Format("%.1e", p.mismatch);
    if (last.empty()) last = "-";
    std::string contact = "-";
    if (e.sticking_count > 0) {
      const StickingInterval& st = e.last_sticking;
      contact = Format("%.3f", st.start) + ".." + (st.open() ? std::string("end") : Format("%.3f", st.end));
      if (e.sticking_count > 1) contact += " (" + std::to_string(e.sticking_count) + ")";
    }
    std::string sliding = "-";
    if (e.sliding_count > 0) sliding = std::to_string(e.sliding_count) + "/" + Format("%.3f", e.sliding_time);
    const std::string rises = Format("%+.1e", e.lyapunov_max_rise_flow) + " / " + Format("%+.1e", e.lyapunov_max_rise_jump);
    // The plant alone: no reference impacts to count or to match.
    const bool alone = e.verdict == "no_reference";
    const std::string impacts = (alone ? std::string("-") : std::to_string(e.reference_impact_count)) + "/" +
                                std::to_string(e.plant_impact_count);
    const std::string me = alone ? "-" : std::to_string(e.missed_impacts) + "/" + std::to_string(e.extra_impacts);
    const char* converged = alone ? "-" : (e.converged ? "yes" : "no");
    std::snprintf(line, sizeof line, "%-20s %-5s %-10s %-8s %-12s %-13s %-28s %-15s %-14s %-21s %7ld %9.2f\n",
                  run.spec.name.c_str(), converged, Format("%.2e", e.d_eps_final).c_str(),
                  Format("%.3f", e.observed_rate).c_str(), impacts.c_str(), me.c_str(), last.c_str(), contact.c_str(),
                  sliding.c_str(), rises.c_str(), run.result.stats.steps, 1e3 * run.result.stats.wall_seconds);
    s << line;
  }
  s << "\n";
  for (const ControllerRun& run : runs) s << run.spec.name << ": " << run.evaluation.Narrative(run.result) << "\n";
  return s.str();
}

}  // namespace hytrack::app
