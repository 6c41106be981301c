#include "check_command.h"

#include <fstream>
#include <iterator>
#include <limits>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/mechanical_reference_spreading_law.h"
#include "hytrack/controllers/mechanical_switching_law.h"
#include "hytrack/controllers/mechanical_theorem_two.h"
#include "hytrack/solver/extended_reference_builder.h"
#include "hytrack/solver/hybrid_simulator.h"
#include "hytrack/scenario/mechanical_scenario.h"
#include "scenario_input.h"

namespace hytrack::app {
namespace {

// |r| below this (relative to max |r|) counts as reaching the origin, which Assumption 1
// excludes: there the impact time of the reference is not defined robustly.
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

}  // namespace

CLI::App* AddCheckCommand(CLI::App& app, CheckOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Check Theorem 2's conditions for a scenario: P = P^T > 0 and the LMI (13) for every law\n"
      "(12), and Assumption 1 for the reference over the horizon.");
  cmd->add_option("FILE", o->scenario, "YAML scenario file (default: the paper's example)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "KEY=VALUE: override a numeric scenario key (repeatable)");
  return cmd;
}

namespace {

// An n-DOF scenario: Assumption 1 for its generated reference, and the model along it.
int CheckMechanical(const MechanicalScenario& s) {
  std::vector<std::string> failed;
  const MechanicalProblem& p = s.problem;
  const PeriodicImpactingReference& ref = *s.generated;
  const int n = p.model->num_dofs();
  std::cout << "Scenario '" << s.name << "': " << p.model->Describe() << ", n = " << n << ", t in [" << p.t0 << ", "
            << p.t_end << "]\n\n"
            << "Theorem 2 in n DOF (docs/n-dof.md), for each law (12) / mirror law:\n";
  for (const MechanicalScenario::Law& law : s.laws) {
    const auto* switching = dynamic_cast<const MechanicalSwitchingLaw*>(law.law.get());
    if (const auto* spreading = dynamic_cast<const MechanicalReferenceSpreadingLaw*>(law.law.get())) {
      std::cout << "  " << law.name << ": reference spreading on the generator's flights continued, window "
                << Num(spreading->window()) << " s, detection delay " << Num(spreading->options().detection_delay)
                << " s, interim mode " << (spreading->options().interim ? "on" : "off")
                << "; no Lyapunov claim (README, \"The other school\")\n";
      continue;
    }
    if (switching == nullptr) {
      std::cout << "  " << law.name << ": computed-torque PD, no Lyapunov claim across impacts\n";
      continue;
    }
    const MechanicalTheoremTwoReport t = CheckMechanicalTheoremTwo(*switching, *p.model);
    std::cout << "  " << law.name << " (eps = " << Num(switching->restitution()) << "):\n" << t.Describe();
    Line(t.Holds(), law.name, "Theorem 2's conditions",
         t.Holds() ? (t.linearization_exact ? "proven for this model" : "at q*; away from it not proven (see above)")
                   : "violated (see above)",
         &failed);
  }
  std::cout << "\nAssumption 1 for the generated reference (period " << Num(ref.options().period) << " s):\n";
  Eigen::RowVectorXd W;
  p.model->CalcGapJacobian(ref.options().q_impact, &W);
  Line(ref.options().period > 0.0, "reference", "non-Zeno",
       "one impact every " + Num(ref.options().period) + " s, W v- = " + Num(W.dot(ref.options().v_pre)) + " < 0", &failed);
  double max_q = 0.0, max_u = 0.0, min_m = std::numeric_limits<double>::infinity();
  const int samples = 2000;
  for (int k = 0; k <= samples; ++k) {
    const double t = p.t0 + ref.options().period * k / samples;
    Eigen::VectorXd q, v;
    ref.Evaluate(t, &q, &v);
    max_q = std::max(max_q, std::max(q.cwiseAbs().maxCoeff(), v.cwiseAbs().maxCoeff()));
    max_u = std::max(max_u, ref.Feedforward(t).cwiseAbs().maxCoeff());
    Eigen::MatrixXd M;
    p.model->CalcMassMatrix(q, &M);
    min_m = std::min(min_m, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff());
  }
  Line(std::isfinite(max_q) && std::isfinite(max_u), "reference", "bounded",
       "max |r| = " + Num(max_q) + ", max |u_ff| = " + Num(max_u) + " (2001 samples of a period)", &failed);
  Line(ref.min_gap() > 0.0, "reference", "off the constraint between impacts",
       std::isfinite(ref.min_gap()) ? "smallest interior g_N = " + Num(ref.min_gap()) + " at tau = " + Num(ref.min_gap_time()) + " s"
                                    : "g_N rises, then falls: no interior minimum",
       &failed);
  Line(min_m > 0.0, "model", "M(q) > 0 along the reference", "smallest eigenvalue " + Num(min_m), &failed);
  // d_ε's invariance under jumps is proven for any model (docs/n-dof.md); here it is checked on
  // this one, whose W may come from a user.
  const double defect = DistanceOf(s).JumpInvarianceDefect(ref.options().q_impact, 200, 1);
  std::cout << "\nd_eps (docs/n-dof.md):\n";
  Line(defect <= 1e-9, "d_eps", "unchanged by a jump of either copy or both",
       "largest relative change " + Num(defect) + " over 200 random states on the constraint near q*", &failed);
  return Verdict(failed);
}

// Reference spreading (issue 23): the window, and — with a closed form — how far the extended
// references of the first reference impact t_k lie from law (12)'s linearisations −r/ε (after
// t_k, the post-impact r) and −εr (before t_k, the pre-impact r), against the first-order
// prediction: velocity differences (a⁻ + a⁺/ε)τ and −(a⁺ + εa⁻)τ, a∓ the two flights'
// accelerations at t_k.
void PrintSpreading(const Scenario& s, const ControllerSpec& c, const TrackingController& law) {
  const HybridProblem problem = s.MakeProblem(c);
  const auto table = BuildExtendedReference(problem, s.solver, *law.ExtendedReferenceRequest());
  std::cout << "  [info ] " << table->Describe() << "\n";
  const ReferenceTrajectory* cf = s.closed_form_reference.get();
  if (cf == nullptr || table->NumImpacts() == 0) return;
  const double eps = law.Restitution();
  const int j = cf->IntervalAt(s.t0);
  const double tk = cf->ImpactTime(j);
  const double a_minus = table->Ante(0, tk).acceleration;
  const double a_plus = table->Post(0, tk).acceleration;
  std::cout << "  [info ] extended references at the impact t = " << Num(tk)
            << " against (12)'s -r/eps and -eps*r (closed form; a- = " << Num(a_minus)
            << ", a+ = " << Num(a_plus) << "):\n"
            << "          tau [s]    ante - (-r/eps): dr1, dr2    predicted dr2   "
               "post - (-eps*r): dr1, dr2     predicted dr2\n";
  for (double tau : {0.001, 0.01, 0.1, 0.5 * table->window(), table->window()}) {
    const State ante = table->Ante(0, tk + tau).r - (-cf->Evaluate(tk + tau, j + 1) / eps);
    const State post = table->Post(0, tk - tau).r - (-eps * cf->Evaluate(tk - tau, j));
    std::cout << "          " << std::left << std::setw(11) << Num(tau) << std::setw(14)
              << Num(ante(0)) << std::setw(15) << Num(ante(1)) << std::setw(16)
              << Num((a_minus + a_plus / eps) * tau) << std::setw(14) << Num(post(0))
              << std::setw(16) << Num(post(1)) << Num(-(a_plus + eps * a_minus) * tau)
              << std::right << "\n";
  }
}

}  // namespace

int RunCheck(const CheckOptions& o) {
  if (!o.scenario.empty()) {
    std::ifstream in(o.scenario);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (IsMechanicalScenario(text)) {
      try {
        return CheckMechanical(LoadMechanicalScenario(text, o.scenario, ParseSetArguments(o.sets)));
      } catch (const std::invalid_argument& e) {
        std::cerr << "hytrack check: " << e.what() << "\n";
        return 2;
      }
    }
  }
  Scenario s;
  try {
    s = LoadScenarioDocument(o.scenario).Build(ParseSetArguments(o.sets));  // valid by construction
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack check: " << e.what() << "\n";
    return 2;
  }
  std::vector<std::string> failed;
  std::cout << "Scenario '" << s.name << "': plant ε = " << s.plant->restitution() << ", force "
            << s.plant->force().Describe() << ", t in [" << s.t0 << ", " << s.t_end << "]\n\n";

  std::cout << "Theorem 2, per controller:\n";
  for (const ControllerSpec& c : s.controllers) {
    const auto law = MakeController(c);
    std::cout << " " << c.name << " (k_p = " << c.gains.kp << ", k_d = " << c.gains.kd
              << ", law's ε = " << law->Restitution() << ")\n";
    const std::optional<LmiReport> report = TheoremTwoConditions(c);
    if (!report) {
      std::cout << "  [n/a  ] not a law (12); Theorem 2 makes no claim about it\n";
      if (law->ExtendedReferenceRequest() != nullptr) PrintSpreading(s, c, *law);
      continue;
    }
    const LmiReport& r = *report;
    Line(r.p_symmetric, c.name, "P = P^T", "", &failed);
    Line(r.p_positive_definite, c.name, "P > 0",
         "eigenvalues in [" + Num(r.p_min_eigenvalue) + ", " + Num(r.p_max_eigenvalue) + "]", &failed);
    Line(r.lmi_max_eigenvalue < 0.0, c.name, "LMI (13): PA + A^T P < 0",
         "max eigenvalue " + Num(r.lmi_max_eigenvalue) +
             (r.Holds() ? ", guaranteed decay V' <= -" + Num(r.decay_rate) + " V" : ""),
         &failed);
    const bool matched = std::fabs(law->Restitution() - s.plant->restitution()) <= 1e-12;
    Line(matched, c.name, "law's ε equals the plant's",
         matched ? "" : Num(law->Restitution()) + " vs " + Num(s.plant->restitution()) +
                            " (Theorem 2 assumes the true ε)",
         &failed);
  }

  // Assumption 1 over the horizon, from the reference copy of a run (it does not depend on the
  // plant or the law). The run uses the PD law, which has no switching surfaces: a switched law
  // could end the run early (a sliding motion ends it with `chattering`) before the reference
  // shows what it does over the horizon.
  SimulatorOptions options = s.solver;
  if (!(options.output_dt > 0.0)) options.output_dt = std::min(0.01, (s.t_end - s.t0) / 1000.0);
  const SimulationResult run =
      HybridSimulator(options).Simulate(s.MakeProblem(s.SpecFor("pd")));
  std::cout << "\nAssumption 1 for the reference (" << ToString(s.reference_source) << "), on [" << s.t0
            << ", " << run.end_time << "]:\n";
  const std::vector<double> impacts = run.arc.ReferenceImpactTimes();
  double min_gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < impacts.size(); ++i) min_gap = std::min(min_gap, impacts[i] - impacts[i - 1]);
  const bool zeno = run.status == SimulationStatus::kReferenceViolatesAssumption1;
  Line(!zeno, "reference", "non-Zeno",
       std::to_string(impacts.size()) + " impacts" +
           (impacts.size() > 1 ? ", shortest interval " + Num(min_gap) + " s" : "") +
           (zeno ? "; " + run.message : ""),
       &failed);
  double max_norm = 0.0, min_norm = std::numeric_limits<double>::infinity(), min_at = s.t0;
  double max_uff = 0.0;
  bool finite = true;
  for (const ArcSample& a : run.arc.samples) {
    const double n = a.r.norm();
    finite = finite && std::isfinite(n);
    max_norm = std::max(max_norm, n);
    if (n < min_norm) { min_norm = n; min_at = a.t; }
    if (s.feedforward) {
      const double u = s.feedforward->Value(a.t, a.r(0), a.r(1), s.feedforward->Piece(a.t, a.t));
      finite = finite && std::isfinite(u);
      max_uff = std::max(max_uff, std::fabs(u));
    }
  }
  Line(finite, "reference", "bounded", "max |r| = " + Num(max_norm) + ", max |u_ff| = " + Num(max_uff), &failed);
  Line(min_norm > kOriginTolerance * std::max(1.0, max_norm), "reference", "inf |r| > 0",
       "min |r| = " + Num(min_norm) + " at t = " + Num(min_at) + " (on the output grid and at the impacts)",
       &failed);
  if (run.reference_impact_drift >= 0.0) {  // measured by the simulator (integrated, closed form)
    std::cout << "  [info ] integrated reference vs the closed form: impact times differ by at most "
              << Num(run.reference_impact_drift) << " s\n";
  }
  if (!run.ReachedEnd() && !zeno) {
    std::cout << "  [info ] the run ended early: " << run.message << "\n";
  }
  return Verdict(failed);
}

}  // namespace hytrack::app
