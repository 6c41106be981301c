#include "check_command.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/controllers/theorem_two_conditions.h"
#include "hytrack/controllers/tracking_error_measure.h"
#include "hytrack/models/impact_configuration.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/simulator.h"
#include "scenario_input.h"

namespace hytrack::app {
namespace {

// (g_N, γ) of the reference below this (relative to its largest size) counts as reaching the
// rest state on the constraint, which Assumption 1 excludes (for the 1-DOF plant: |r| → 0):
// there the impact time of the reference is not defined robustly.
constexpr double kOriginTolerance = 1e-8;

// Prints one condition; a failing one is added to `failed` under `owner`.
void Line(bool holds, const std::string& owner, const std::string& what, const std::string& detail,
          std::vector<std::string>* failed) {
  std::cout << "  [" << (holds ? "holds" : "FAILS") << "] " << what;
  if (!detail.empty()) std::cout << ": " << detail;
  std::cout << "\n";
  if (!holds) failed->push_back(owner + ": " + what);
}

// The closing lines and the exit code: 0 when every condition holds, 1 otherwise.
int Verdict(const std::vector<std::string>& failed) {
  if (failed.empty()) {
    std::cout << "\nAll conditions hold.\n";
    return 0;
  }
  std::cout << "\nNot satisfied:\n";
  for (const std::string& f : failed) std::cout << "  " << f << "\n";
  return 1;
}

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

// Reference spreading: the window, and — for the 1-DOF plant with a closed form — how far the
// extended references of the first reference impact t_k lie from law (12)'s linearisations
// −r/ε (after t_k, the post-impact r) and −εr (before t_k, the pre-impact r), against the
// first-order prediction: velocity differences (a⁻ + a⁺/ε)τ and −(a⁺ + εa⁻)τ, a∓ the two
// flights' accelerations at t_k.
void PrintSpreading(const Scenario& s, const ControllerSpec& c, const TrackingLaw& law) {
  const HybridProblem problem = s.MakeProblem(c);
  const auto table = BuildExtendedReference(problem, s.solver, *law.ExtendedReferenceRequest());
  std::cout << "  [info ] " << table->Describe() << "\n";
  const auto* one = dynamic_cast<const OneDofReference*>(s.reference.get());
  const ReferenceTrajectory* cf = one != nullptr ? one->closed_form() : nullptr;
  if (cf == nullptr || table->NumImpacts() == 0) return;
  const double eps = law.Restitution();
  const int j = cf->IntervalAt(s.t0);
  const double tk = cf->ImpactTime(j);
  ReferenceSample ante, post;
  table->Ante(0, tk, &ante);
  table->Post(0, tk, &post);
  const double a_minus = ante.a(0), a_plus = post.a(0);
  std::cout << "  [info ] extended references at the impact t = " << Num(tk)
            << " against (12)'s -r/eps and -eps*r (closed form; a- = " << Num(a_minus) << ", a+ = " << Num(a_plus)
            << "):\n"
            << "          tau [s]    ante - (-r/eps): dr1, dr2    predicted dr2   "
               "post - (-eps*r): dr1, dr2     predicted dr2\n";
  for (double tau : {0.001, 0.01, 0.1, 0.5 * table->window(), table->window()}) {
    table->Ante(0, tk + tau, &ante);
    table->Post(0, tk - tau, &post);
    const State a = State(ante.q(0), ante.v(0)) - (-cf->Evaluate(tk + tau, j + 1) / eps);
    const State p = State(post.q(0), post.v(0)) - (-eps * cf->Evaluate(tk - tau, j));
    std::cout << "          " << std::left << std::setw(11) << Num(tau) << std::setw(14) << Num(a(0)) << std::setw(15)
              << Num(a(1)) << std::setw(16) << Num((a_minus + a_plus / eps) * tau) << std::setw(14) << Num(p(0))
              << std::setw(16) << Num(p(1)) << Num(-(a_plus + eps * a_minus) * tau) << std::right << "\n";
  }
}

// Theorem 2 for each law that claims it; reference spreading's window; no claim for PD.
void CheckLaws(const Scenario& s, std::vector<std::string>* failed) {
  std::cout << "Theorem 2, per law" << (s.num_dofs() > 1 ? " (in n DOF: docs/theory/n-dof.md)" : "") << ":\n";
  for (const ControllerSpec& c : s.controllers) {
    const std::shared_ptr<const TrackingLaw> law = MakeLaw(c, s.SetupFor(c));
    if (law == nullptr) {
      std::cout << " " << c.name << ": u = 0, no law\n";
      continue;
    }
    std::cout << " " << c.name << " (k_p = " << FormatMatrix(c.gains.kp) << ", k_d = " << FormatMatrix(c.gains.kd)
              << ", law's eps = " << Num(law->Restitution()) << ")\n";
    const std::optional<TheoremTwoReport> report = TheoremTwoConditions(s, c);
    if (!report) {
      std::cout << "  [n/a  ] not a law (12); Theorem 2 makes no claim about it\n";
      if (law->ExtendedReferenceRequest() != nullptr && s.has_reference()) PrintSpreading(s, c, *law);
      continue;
    }
    std::cout << report->Describe();
    Line(report->GainsHold(), c.name, "Theorem 2's conditions on P and the gains",
         report->GainsHold() ? (report->linearization_exact ? "proven for this model" : "at q*; away from it not proven (see above)")
                             : report->FailedCondition(),
         failed);
    Line(report->restitution_matches, c.name, "law's eps equals the plant's",
         report->restitution_matches ? "" : Num(law->Restitution()) + " vs " + Num(s.model->restitution()) + " (Theorem 2 assumes the true eps)",
         failed);
  }
}

// Assumption 1 over the horizon, from the reference copy of a run (it does not depend on the
// plant or the law). The run uses the PD law, which has no switching surfaces: a switched law
// could end the run early (a sliding motion ends it with `chattering`) before the reference shows
// what it does over the horizon.
void CheckReference(const Scenario& s, std::vector<std::string>* failed) {
  SimulatorOptions options = s.solver;
  if (!(options.output_dt > 0.0)) options.output_dt = std::min(0.01, (s.t_end - s.t0) / 1000.0);
  const SimulationResult run = Simulator(options).Simulate(s.MakeProblem(s.SpecFor("pd")));
  std::cout << "\nAssumption 1 for the reference (" << ToString(s.reference_source) << "), on [" << s.t0 << ", "
            << run.end_time << "]:\n";
  const std::vector<double> impacts = run.arc.ReferenceImpactTimes();
  double min_gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < impacts.size(); ++i) min_gap = std::min(min_gap, impacts[i] - impacts[i - 1]);
  const bool zeno = run.status == SimulationStatus::kReferenceViolatesAssumption1;
  Line(!zeno, "reference", "non-Zeno",
       std::to_string(impacts.size()) + " impacts" + (impacts.size() > 1 ? ", shortest interval " + Num(min_gap) + " s" : "") +
           (zeno ? "; " + run.message : ""),
       failed);
  // Bounded, and away from rest on the constraint: (g_N(r), W r_v) bounded away from (0, 0)
  // (for the 1-DOF plant inf |r| > 0).
  double max_norm = 0.0, min_norm = std::numeric_limits<double>::infinity(), min_at = s.t0, max_uff = 0.0, min_m = min_norm;
  bool finite = true;
  Eigen::VectorXd u;
  Eigen::RowVectorXd W;
  Eigen::MatrixXd M;
  for (const ArcSample& a : run.arc.samples) {
    const double size = std::max(a.r_q.cwiseAbs().maxCoeff(), a.r_v.cwiseAbs().maxCoeff());
    s.model->CalcGapJacobian(a.r_q, &W);
    const double rest = std::hypot(s.model->CalcGap(a.r_q), W.dot(a.r_v));
    finite = finite && std::isfinite(size);
    max_norm = std::max(max_norm, size);
    if (rest < min_norm) {
      min_norm = rest;
      min_at = a.t;
    }
    s.reference->CalcFeedforward(a.t, s.reference->Piece(a.t, a.t), &u);
    finite = finite && u.allFinite();
    max_uff = std::max(max_uff, u.cwiseAbs().maxCoeff());
    s.model->CalcMassMatrix(a.r_q, &M);
    min_m = std::min(min_m, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff());
  }
  Line(finite, "reference", "bounded", "max |r| = " + Num(max_norm) + ", max |u_ff| = " + Num(max_uff), failed);
  Line(min_norm > kOriginTolerance * std::max(1.0, max_norm), "reference", "inf |(g_N(r), W r_v)| > 0 (inf |r| > 0 for one DOF)",
       "min = " + Num(min_norm) + " at t = " + Num(min_at) + " (on the output grid and at the impacts)", failed);
  if (s.generated) {
    const PeriodicImpactingReference& ref = *s.generated;
    Line(ref.min_gap() > 0.0, "reference", "off the constraint between impacts",
         std::isfinite(ref.min_gap()) ? "smallest interior g_N = " + Num(ref.min_gap()) + " at tau = " + Num(ref.min_gap_time()) + " s"
                                      : "g_N rises, then falls: no interior minimum",
         failed);
  }
  if (s.num_dofs() > 1) Line(min_m > 0.0, "model", "M(q) > 0 along the reference", "smallest eigenvalue " + Num(min_m), failed);
  if (run.reference_impact_drift >= 0.0) {  // measured by the simulator (integrated, closed form)
    std::cout << "  [info ] integrated reference vs the closed form: impact times differ by at most "
              << Num(run.reference_impact_drift) << " s\n";
  }
  if (!run.ReachedEnd() && !zeno) std::cout << "  [info ] the run ended early: " << run.message << "\n";
  // d_ε's invariance under jumps is proven for any model (docs/theory/n-dof.md); here it is checked on
  // this one, whose W may come from a user.
  const TrackingErrorMeasure measure(s.model, s.q_impact, s.model->restitution());
  const double defect = measure.JumpInvarianceDefect(s.q_impact, 200, 1);
  std::cout << "\nd_eps:\n";
  Line(defect <= 1e-9, "d_eps", "unchanged by a jump of either copy or both",
       "largest relative change " + Num(defect) + " over 200 random states on the constraint near q*", failed);
}

// --solve-impact-configuration: the model alone (no reference, no law), so that a q_impact off the
// constraint does not stop the search for one on it.
int SolveImpact(const CheckOptions& o) {
  Scenario s;
  ImpactConfiguration c;
  const Eigen::VectorXd guess =
      Eigen::Map<const Eigen::VectorXd>(o.impact_guess.data(), static_cast<Eigen::Index>(o.impact_guess.size()));
  try {
    s = LoadScenarioDocument(o.scenario).BuildModelAlone(ParseSetArguments(o.sets));
    try {
      c = SolveImpactConfiguration(*s.model, guess);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--solve-impact-configuration: " + std::string(e.what()));
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack check: " << e.what() << "\n";
    return 2;
  }
  std::cout << "Model: " << s.model->Describe() << "\n";
  if (!c.converged) {
    std::cout << "no configuration on the constraint found near q = " << FormatVector(c.q) << " after " << c.iterations
              << " Newton steps: g_N = " << FormatShortest(c.gap) << ", W = " << FormatVector(c.W.transpose())
              << " (W vanishes or the steps stalled; try another guess)\n";
    return 1;
  }
  std::cout << "q* = " << FormatVector(c.q) << ": g_N(q*) = " << FormatShortest(c.gap) << " after " << c.iterations
            << " Newton steps, |q* - guess| = " << FormatShortest((c.q - guess).norm())
            << "\nW(q*) = " << FormatVector(c.W.transpose()) << ": a pre-impact velocity v_pre needs W v_pre < 0, e.g. -W^T / |W| = "
            << FormatVector((-c.W.transpose() / c.W.norm()).array() + 0.0) << " times a speed\n"
            << "in the scenario: reference: {q_impact: " << FormatVector(c.q) << ", v_pre: ..., period: ...}\n";
  return 0;
}

}  // namespace

CLI::App* AddCheckCommand(CLI::App& app, CheckOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Check Theorem 2's conditions for a scenario: P = P^T > 0 and the LMI (13) for every law\n"
      "(12), and Assumption 1 for the reference over the horizon.");
  cmd->add_option("FILE", o->scenario, "YAML scenario file (default: the paper's example)")->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "KEY=VALUE: override a scenario key (repeatable)");
  cmd->add_option("--solve-impact-configuration", o->impact_guess,
                  "Q1,...,QN: find q* on the constraint (g_N(q*) = 0) near this guess, for reference.q_impact, "
                  "instead of the checks (the scenario's reference is not needed)")
      ->delimiter(',');
  return cmd;
}

int RunCheck(const CheckOptions& o) {
  if (!o.impact_guess.empty()) return SolveImpact(o);
  Scenario s;
  try {
    s = LoadScenarioDocument(o.scenario).Build(ParseSetArguments(o.sets));  // valid by construction
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack check: " << e.what() << "\n";
    return 2;
  }
  std::vector<std::string> failed;
  std::cout << "Scenario '" << s.name << "': " << s.model->Describe() << ", n = " << s.num_dofs() << ", t in [" << s.t0 << ", "
            << s.t_end << "]\n\n";
  CheckLaws(s, &failed);
  if (s.has_reference()) {
    CheckReference(s, &failed);
  } else {
    std::cout << "\nNo reference: Assumption 1 and d_eps do not apply (the plant runs alone).\n";
  }
  return Verdict(failed);
}

}  // namespace hytrack::app
