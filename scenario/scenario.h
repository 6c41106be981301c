#pragma once

/// @file
/// A complete experiment for a model of any n: the model, the reference (or none: the plant
/// alone), the laws, the initial state, the horizon and the solver options. The `compare`,
/// `simulate` and `sweep` commands and the Python module run Scenarios.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/expression_law.h"
#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/controllers/theorem_two_conditions.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/reference.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/implementation_options.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// One law of a scenario: a registry name (or "none": u = 0) and its parameters.
struct ControllerSpec {
  std::string name;        ///< "pd", "ideal", "dissipative", …, or a law's own (expression, Python)
  ControllerGains gains;   ///< K_p, K_d, P and the law's ε
  ImplementationOptions implementation;  ///< sampling, delay, saturation, noise
  /// The options of "reference-spreading" and "hybrid-pd" (ignored by the other laws); unset
  /// means ReferenceSpreadingPreset(name).
  std::optional<ReferenceSpreadingOptions> spreading;
  /// Set for a law written in the scenario file (`type: expression`); the name is then its own.
  std::shared_ptr<const ExpressionLawDefinition> expression;
  /// Set for a law given by the caller (e.g. a Python law): builds it from this spec and the
  /// scenario's setup.
  std::function<std::shared_ptr<const TrackingLaw>(const ControllerSpec&, const LawSetup&)> factory;
  /// The values the caller set for this run by key ("gains.kp", "constants.k", "x1_0", …: the
  /// overrides of a run, a sweep point's axis values), for laws that read them (Python laws get
  /// them as `params`). Empty when none were set.
  std::map<std::string, double> parameters;
};

/// The name of the "law" that applies u = 0 (a plant without a law).
inline constexpr const char* kNoLaw = "none";

/// The law of `spec` on `setup`: the registry's by name, the expression law the scenario
/// defines, the caller's factory, or null for kNoLaw.
/// @throws std::invalid_argument for an unknown name, invalid gains or a bad expression.
std::shared_ptr<const TrackingLaw> MakeLaw(const ControllerSpec& spec, const LawSetup& setup);

/// Everything one experiment needs; validated by IsValid() (one path) before it runs.
struct Scenario {
  std::string name = "paper";
  std::string description;
  /// The file it came from, for messages ("(embedded paper scenario)" for Paper()).
  std::string source;
  /// "plant" (the 1-DOF plant (1) of a `plant:` file), linear, planar_arm, urdf, expression or
  /// python.
  std::string model_type = "plant";
  std::shared_ptr<const MechanicalModel> model;
  /// The reference; null: the plant alone (its laws read only t, q, v).
  std::shared_ptr<const Reference> reference;
  ReferenceSource reference_source = ReferenceSource::kIntegrated;
  /// r(t0) of the integrated reference copy; empty: the closed form at t0.
  Eigen::VectorXd r_q0, r_v0;
  /// The configuration the laws (12) and [11] linearise the impact map at, and the error
  /// measure's q*: the reference's impact configuration (0 for the 1-DOF plant).
  Eigen::VectorXd q_impact;
  /// x(t0) = (q0, v0) [the model's units]; for the 1-DOF plant x1 = q0(0), x2 = v0(0).
  Eigen::VectorXd q0, v0;
  double t0 = 0.0;
  double t_end = 30.0;
  /// α [1/s] of persistent contact's constraint stabilisation (HybridProblem).
  double contact_stabilization = 10.0;
  std::vector<ControllerSpec> controllers;
  SimulatorOptions solver;
  /// P of Theorem 2's V used to evaluate every law (the same yardstick for all), 2n × 2n.
  Eigen::MatrixXd evaluation_P = ControllerGains::PaperP();
  /// Impacts this close to t_end, relative to max(1 s, t_end − t0), are not counted
  /// (TrackingEvaluationOptions::horizon_tolerance). ≥ 0.
  double horizon_tolerance = TrackingEvaluationOptions().horizon_tolerance;
  /// Set for the paper's bouncing ball (Section V): its parameters, for reports.
  std::optional<BouncingBallParameters> bouncing_ball;
  /// Set when the reference is the generated periodic one (`model:` files).
  std::shared_ptr<const PeriodicImpactingReference> generated;

  /// The paper's Section V scenario: G = 10, ε = 1/2, v = 5, x(0) = (2, 10), t ∈ [0, 30],
  /// dt = 0.01, (k_p, k_d) = (0.2, 0.4), the paper's P, integrated reference, laws pd, ideal,
  /// dissipative.
  static Scenario Paper();

  /// The laws a scenario with a reference compares when it names none: pd, ideal, dissipative
  /// for the 1-DOF plant, pd for the others.
  std::vector<std::string> DefaultControllerNames() const;

  int num_dofs() const { return model ? model->num_dofs() : 0; }
  bool has_reference() const { return reference != nullptr; }

  /// What the registry builds `spec`'s law from: the model, the spec's gains, q_impact and the
  /// spreading options.
  LawSetup SetupFor(const ControllerSpec& spec) const;
  /// The closed-loop problem for one law (kNoLaw: u = 0).
  /// @throws std::invalid_argument when the law is unknown or the problem invalid.
  HybridProblem MakeProblem(const ControllerSpec& controller) const;

  /// The scenario's law named `name`, or — for a law the scenario does not list — that law
  /// with the first law's gains and implementation.
  ControllerSpec SpecFor(const std::string& name) const;
  /// Replaces the laws by SpecFor() of each name, in order.
  void SelectControllers(const std::vector<std::string>& names);

  /// The window over which d_eps_ultimate is measured [s]: one period of the reference when it
  /// is the paper's bouncing ball or the generated periodic reference, else a tenth of the
  /// horizon.
  double UltimateWindow() const;
  /// How every law of the scenario is evaluated: d_ε with the model's ε at q_impact and V with
  /// evaluation_P. Empty (null members) without a reference.
  TrackingYardstick Yardstick() const;

  /// Checks everything a run needs (model, laws known and valid, solver options, horizon,
  /// states, a closed form when the reference is analytic, the method for every law).
  bool IsValid(std::string* error) const;
};

/// Theorem 2's conditions for `spec`'s law on the scenario's model (P = Pᵀ ≻ 0, the LMI (13),
/// and for n > 1 the jump conditions; CheckTheoremTwo), or nullopt for a law that does not
/// claim them (TrackingLaw::RequiresTheoremTwo(), e.g. PD).
/// @throws std::invalid_argument for an unknown law or invalid gains.
std::optional<TheoremTwoReport> TheoremTwoConditions(const Scenario& scenario, const ControllerSpec& spec);

/// The rows of the output grid each run will record, (t_end − t0)/output_dt + 1 (0 without a
/// grid); the jump rows come on top.
double EstimatedGridRows(const Scenario& scenario);

/// False when the grid would exceed `limit` rows, with a message that names `--t-end` and
/// `solver.output_dt`, the estimate and what to do (a larger dt, or --dt 0 for no grid).
bool CheckGridSize(const Scenario& scenario, double limit, std::string* error);

}  // namespace hytrack
