#include "comparison_report.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/solver/hybrid_arc.h"

namespace hytrack::app {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json StateJson(const State& s) { return json::array({s(0), s(1)}); }

json MatrixJson(const Eigen::Matrix2d& P) {
  return json::array({json::array({P(0, 0), P(0, 1)}), json::array({P(1, 0), P(1, 1)})});
}

std::string Format(const char* fmt, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

json ScenarioJson(const Scenario& s) {
  json j;
  j["name"] = s.name;
  j["plant"] = {{"restitution", s.plant->restitution()}, {"force", s.plant->force().Describe()}};
  j["feedforward"] = s.feedforward ? json(s.feedforward->Describe()) : json(nullptr);
  j["reference"] = {{"source", ToString(s.reference_source)},
                    {"r0", StateJson(s.r0)},
                    {"closed_form", s.closed_form_reference
                                        ? json(s.closed_form_reference->Describe())
                                        : json(nullptr)}};
  if (s.bouncing_ball) {
    j["bouncing_ball"] = {{"G", s.bouncing_ball->gravity},
                          {"epsilon", s.bouncing_ball->restitution},
                          {"v", s.bouncing_ball->launch_speed}};
  }
  j["x0"] = StateJson(s.x0);
  j["t0"] = s.t0;
  j["t_end"] = s.t_end;
  j["dt"] = s.solver.output_dt;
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
    controllers.push_back({{"name", c.name},
                           {"implementation",
                            {{"sample_period", im.sample_period},
                             {"delay", im.delay},
                             {"u_max", im.saturated() ? json(im.u_max) : json(nullptr)},
                             {"noise_std", {im.noise_std(0), im.noise_std(1)}},
                             {"seed", im.seed}}},
                           {"kp", c.gains.kp},
                           {"kd", c.gains.kd},
                           {"P", MatrixJson(c.gains.P)},
                           {"epsilon", MakeController(c)->Restitution()}});
  }
  j["controllers"] = controllers;
  j["evaluation_P"] = MatrixJson(s.evaluation_P);
  j["horizon_tolerance"] = s.horizon_tolerance;
  return j;
}

json ControllerJson(const ControllerRun& run) {
  const SimulationResult& r = run.result;
  const TrackingEvaluation& e = run.evaluation;
  json j;
  j["name"] = run.spec.name;
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["end_time"] = r.end_time;
  j["converged"] = e.converged;
  j["reference_impacts"] = e.reference_impacts;
  j["plant_impacts"] = e.plant_impacts;
  json sticking = json::array();
  for (const StickingInterval& s : e.sticking) {
    sticking.push_back({{"start", s.start}, {"end", s.open() ? json(nullptr) : json(s.end)}});
  }
  j["sticking"] = sticking;
  // Sliding motions with Filippov's quantities at their start and end (the event log's).
  json sliding = json::array();
  for (const SlidingInterval& i : e.sliding) {
    auto at = [](double t, const SlidingInfo& si) {
      return json{{"t", t},
                  {"alpha", Number(si.alpha)},
                  {"rate_positive", si.rate_positive},
                  {"rate_negative", si.rate_negative}};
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
  j["sliding"] = sliding;
  // The lists above keep their first list_cap entries; the counts are exact.
  j["verdict"] = e.verdict;
  j["time_to_converge"] = Number(e.time_to_converge);
  j["reference_impact_count"] = e.reference_impact_count;
  j["impacts_at_horizon"] = {{"reference", e.reference_impacts_at_horizon}, {"plant", e.plant_impacts_at_horizon}};
  j["plant_impact_count"] = e.plant_impact_count;
  j["sticking_count"] = e.sticking_count;
  j["sliding_count"] = e.sliding_count;
  j["sliding_time"] = e.sliding_time;
  j["list_cap"] = e.list_cap;
  j["omitted"] = {{"reference_impacts", e.reference_impact_count - static_cast<long>(e.reference_impacts.size())},
                  {"plant_impacts", e.plant_impact_count - static_cast<long>(e.plant_impacts.size())},
                  {"impact_mismatch", e.reference_impact_count - static_cast<long>(e.impact_pairs.size())},
                  {"sticking", e.sticking_count - static_cast<long>(e.sticking.size())},
                  {"sliding", e.sliding_count - static_cast<long>(e.sliding.size())}};
  j["d_eps_initial"] = e.d_eps_initial;
  j["d_eps_final"] = e.d_eps_final;
  j["d_eps_ultimate"] = e.d_eps_ultimate;
  j["u_requested_max"] = r.u_requested_max;
  j["saturated_fraction"] = r.saturated_fraction;
  j["observed_rate"] = Number(e.observed_rate);
  j["lyapunov_max_rise"] = {{"flow", Number(e.lyapunov_max_rise_flow)},
                            {"jump", Number(e.lyapunov_max_rise_jump)},
                            {"sliding", Number(e.lyapunov_max_rise_sliding)}};
  json mismatch = json::array();
  for (const ImpactPair& p : e.impact_pairs) mismatch.push_back(Number(p.mismatch));
  j["impact_mismatch"] = mismatch;
  j["missed_impacts"] = e.missed_impacts;
  j["extra_impacts"] = e.extra_impacts;
  j["max_impact_mismatch"] = Number(e.max_matched_mismatch);
  j["last_impact_mismatch"] = e.last_matched.empty() ? json(nullptr) : Number(e.last_matched.back().mismatch);
  j["mode_switches"] = r.mode_switches;
  j["reference_impact_drift"] = r.reference_impact_drift >= 0.0 ? json(r.reference_impact_drift)
                                                                : json(nullptr);
  j["stats"] = {{"steps", r.stats.steps},
                {"rhs_evals", r.stats.rhs_evals},
                {"root_evals", r.stats.root_evals},
                {"restarts", r.stats.restarts},
                {"certified_roots", r.stats.certified_roots},
                {"sampled_steps", r.stats.sampled_steps},
                {"wall_seconds", r.stats.wall_seconds}};
  j["narrative"] = e.Narrative(r);
  return j;
}

json SummaryJson(const Scenario& scenario, const std::vector<ControllerRun>& runs) {
  json j;
  j["schema_version"] = 1;
  j["scenario"] = ScenarioJson(scenario);
  json controllers = json::array();
  for (const ControllerRun& run : runs) controllers.push_back(ControllerJson(run));
  j["controllers"] = controllers;
  return j;
}

namespace {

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

}  // namespace

std::string ArcCsvRow(const ArcSample& s, const RowMeasures& m) {
  std::string line;
  line.reserve(256);
  Append(&line, s.t);
  for (int v : {s.j_r, s.j_x}) {
    line += ',';
    Append(&line, v);
  }
  for (double v : {s.r(0), s.r(1), s.x(0), s.x(1), s.u}) {
    line += ',';
    Append(&line, v);
  }
  // mode: the case index, or "m+|m-" on a sliding motion (e.g. 0|2: between cases a and c).
  line += ',';
  Append(&line, s.mode);
  if (s.sliding()) {
    line += '|';
    Append(&line, s.sliding_mode);
  }
  for (double v : {m.euclidean, m.d_eps, m.lyapunov}) {
    line += ',';
    Append(&line, v);
  }
  line += '\n';
  return line;
}

std::string EventCsvRow(const HybridEvent& e) {
  char line[640];
  std::snprintf(line, sizeof line,
                "%.17g,%s,%s,%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%s\n",
                e.t, ToString(e.kind).c_str(), ToString(e.copy).c_str(), e.j_r, e.j_x,
                e.mode_before, e.mode_after, e.pre(0), e.pre(1), e.pre(2), e.pre(3), e.post(0),
                e.post(1), e.post(2), e.post(3), e.value, e.sliding.reason.c_str());
  return line;
}

std::string ComparisonTable(const std::vector<ControllerRun>& runs) {
  std::ostringstream s;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-5s %-10s %-8s %-12s %-13s %-28s %-15s %-14s %-21s %7s %9s\n",
                "controller", "conv", "d_eps end", "rate/s", "impacts r/x", "missed/extra",
                "last mismatches [s]", "sticking", "sliding n/s", "V max rise flow/jump", "steps",
                "wall ms");
  s << line;
  for (const ControllerRun& run : runs) {
    const TrackingEvaluation& e = run.evaluation;
    std::string last;
    for (const ImpactPair& p : e.last_matched) last += (last.empty() ? "" : " ") + Format("%.1e", p.mismatch);
    if (last.empty()) last = "-";
    std::string sticking = "-";
    if (e.sticking_count > 0) {
      const StickingInterval& st = e.last_sticking;
      sticking = Format("%.3f", st.start) + ".." + (st.open() ? std::string("end") : Format("%.3f", st.end));
      if (e.sticking_count > 1) sticking += " (" + std::to_string(e.sticking_count) + ")";
    }
    std::string sliding = "-";
    if (e.sliding_count > 0) sliding = std::to_string(e.sliding_count) + "/" + Format("%.3f", e.sliding_time);
    const std::string rises = Format("%+.1e", e.lyapunov_max_rise_flow) + " / " +
                              Format("%+.1e", e.lyapunov_max_rise_jump);
    const std::string impacts = std::to_string(e.reference_impact_count) + "/" +
                                std::to_string(e.plant_impact_count);
    const std::string me = std::to_string(e.missed_impacts) + "/" + std::to_string(e.extra_impacts);
    std::snprintf(line, sizeof line, "%-20s %-5s %-10s %-8s %-12s %-13s %-28s %-15s %-14s %-21s %7ld %9.2f\n",
                  run.spec.name.c_str(), e.converged ? "yes" : "no",
                  Format("%.2e", e.d_eps_final).c_str(), Format("%.3f", e.observed_rate).c_str(),
                  impacts.c_str(), me.c_str(), last.c_str(), sticking.c_str(), sliding.c_str(),
                  rises.c_str(),
                  run.result.stats.steps, 1e3 * run.result.stats.wall_seconds);
    s << line;
  }
  s << "\n";
  for (const ControllerRun& run : runs) {
    s << run.spec.name << ": " << run.evaluation.Narrative(run.result) << "\n";
  }
  return s.str();
}

}  // namespace hytrack::app
