#pragma once

/// @file
/// A complete experiment: plant, reference, controllers, initial state, horizon and solver
/// options. The `compare`, `simulate` and `sweep` commands and the Python module run Scenarios.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/expression_law.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/plant.h"
#include "hytrack/models/reference_trajectory.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack {

/// One controller of a scenario: a registry name and its parameters.
struct ControllerSpec {
  std::string name;        ///< "pd", "ideal", "dissipative", "dissipative-printed"
  ControllerGains gains;   ///< k_p, k_d, P and the law's ε
  ImplementationOptions implementation;  ///< sampling, delay, saturation, noise
  /// The options of "reference-spreading" and "hybrid-pd" (ignored by the other laws); unset
  /// means ReferenceSpreadingPreset(name).
  std::optional<ReferenceSpreadingOptions> spreading;
  /// Set for a law written in the scenario file (`type: expression`); the name is then its own.
  std::shared_ptr<const ExpressionLawDefinition> expression;
  /// Set for a law given by the caller (e.g. a Python law): builds it from this spec (its gains
  /// and parameters).
  std::function<std::shared_ptr<const TrackingController>(const ControllerSpec&)> factory;
  /// The values the caller set for this run by key ("gains.kp", "constants.k", "x1_0", …: the
  /// overrides of a run, a sweep point's axis values), for laws that read them (Python laws get
  /// them as `params`). Empty when none were set.
  std::map<std::string, double> parameters;
};

/// The law of `spec`: the registry's by name, or the expression law the scenario defines.
/// @throws std::invalid_argument for an unknown name, invalid gains or a bad expression.
std::shared_ptr<const TrackingController> MakeController(const ControllerSpec& spec);

/// Theorem 2's conditions (P = Pᵀ ≻ 0 and the LMI (13)) for `spec`'s gains, or nullopt for a
/// law that does not claim them (TrackingController::RequiresTheoremTwo(), e.g. PD).
/// @throws std::invalid_argument for an unknown law or invalid gains.
std::optional<LmiReport> TheoremTwoConditions(const ControllerSpec& spec);

/// Everything one experiment needs; validated by IsValid() (one path) before it runs.
struct Scenario {
  std::string name = "paper";
  std::shared_ptr<const Plant> plant;
  std::shared_ptr<const Force> feedforward;                   ///< u_ff; null means 0
  std::shared_ptr<const ReferenceTrajectory> closed_form_reference;  ///< optional
  ReferenceSource reference_source = ReferenceSource::kIntegrated;
  State r0 = State::Zero();  ///< r(t0, 0) [m, m/s]
  State x0 = State::Zero();  ///< x(t0, 0) [m, m/s]
  double t0 = 0.0;
  double t_end = 30.0;
  std::vector<ControllerSpec> controllers;
  SimulatorOptions solver;
  /// P of Theorem 2's V used to evaluate every controller (the same yardstick for all).
  Eigen::Matrix2d evaluation_P = ControllerGains().P;
  /// Impacts this close to t_end, relative to max(1 s, t_end − t0), are not counted
  /// (TrackingEvaluationOptions::horizon_tolerance). ≥ 0.
  double horizon_tolerance = TrackingEvaluationOptions().horizon_tolerance;
  /// Set for the paper's bouncing ball (Section V): its parameters, for reports.
  std::optional<BouncingBallParameters> bouncing_ball;

  /// The paper's Section V scenario with all four registered laws' defaults: G = 10, ε = 1/2,
  /// v = 5, x(0) = (2, 10), t ∈ [0, 30], dt = 0.01, (k_p, k_d) = (0.2, 0.4), the paper's P,
  /// integrated reference, controllers pd, ideal, dissipative.
  static Scenario Paper();

  /// The laws a scenario compares when it names none: pd, ideal, dissipative.
  static std::vector<std::string> DefaultControllerNames();

  /// The closed-loop problem for one controller.
  /// @throws std::invalid_argument when the controller is unknown or the problem invalid.
  HybridProblem MakeProblem(const ControllerSpec& controller) const;

  /// The scenario's controller named `name`, or — for a law the scenario does not list — that
  /// law with the first controller's gains.
  ControllerSpec SpecFor(const std::string& name) const;

  /// Replaces the controllers by SpecFor() of each name, in order.
  void SelectControllers(const std::vector<std::string>& names);

  /// The window over which d_eps_ultimate is measured [s]: one period of the reference when it
  /// is the paper's bouncing ball (the period of (14)), else a tenth of the horizon.
  double UltimateWindow() const;

  /// Checks everything a run needs (plant, controllers known and valid, solver options,
  /// horizon, states, a closed form when the reference is analytic).
  bool IsValid(std::string* error) const;

 private:
  HybridProblem Assemble(const ControllerSpec& spec) const;
};

/// The rows of the output grid each run will record, (t_end − t0)/output_dt + 1 (0 without a
/// grid); the jump rows come on top.
double EstimatedGridRows(const Scenario& scenario);

/// False when the grid would exceed `limit` rows, with a message that names `--t-end` and
/// `solver.output_dt`, the estimate and what to do (a larger dt, or --dt 0 for no grid).
bool CheckGridSize(const Scenario& scenario, double limit, std::string* error);

}  // namespace hytrack
