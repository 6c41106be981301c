#pragma once

/// @file
/// n-DOF scenario files (issue 21): a YAML file with a top-level `model:` key describes a
/// MechanicalModel (linear, planar_arm, urdf, expression, or python: given by the caller), a
/// generated periodic reference, the plant's initial state, the computed-torque PD gains, the
/// implementation (sampled data, delay, saturation, noise) and the solver options. `hytrack simulate FILE`
/// and `hytrack compare --scenario FILE` run it. Keys are listed in the README, "n degrees of
/// freedom".

#include <memory>
#include <string>
#include <vector>

#include "hytrack/controllers/mechanical_distance.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/mechanical_simulator.h"

namespace hytrack {

/// A complete n-DOF experiment.
struct MechanicalScenario {
  std::string name = "mechanical";
  std::string source;  ///< the file it came from, for messages
  std::string model_type;  ///< linear, planar_arm, urdf, expression or python
  MechanicalProblem problem;  ///< model, reference, law (the first of `laws`), x0, horizon
  /// The file's generated reference (`reference:`), which problem.reference is.
  std::shared_ptr<const PeriodicImpactingReference> generated;
  SimulatorOptions solver;
  Eigen::MatrixXd kp, kd;  ///< the gains (n × n), shared by every law
  /// `controllers:` in the file's order (default: pd): "pd" the computed-torque PD,
  /// "dissipative" law (12) with the model's ε and "ideal" the mirror law (ε = 1), both
  /// MechanicalSwitchingLaw linearised at the reference's impact configuration with P =
  /// SynthesizeMechanicalP(K_p, K_d, M(q*)).
  struct Law {
    std::string name;
    std::shared_ptr<const MechanicalTrackingLaw> law;
  };
  std::vector<Law> laws;
  /// Every law the scenario can run (pd, dissipative, ideal; the switching laws when the gains
  /// give them a Lyapunov matrix), whatever `controllers:` selects.
  std::vector<Law> available_laws;
  /// Replaces `laws` (and problem.law) by `names`, in that order.
  /// @throws std::invalid_argument naming a law that is not available.
  void SelectLaws(const std::vector<std::string>& names);
  /// The problem with law `k` of `laws`.
  MechanicalProblem ProblemFor(std::size_t k) const {
    MechanicalProblem p = problem;
    p.law = laws.at(k).law;
    return p;
  }
};

/// The impact matching of an n-DOF run by the 1-DOF rule (TrackingEvaluator, fed the run's
/// impact events: each reference impact's nearest plant impact, matched when nearer than half
/// the interval to the neighbouring reference impacts; impacts within `horizon_tolerance` of
/// t_end counted for neither copy). Only the impact fields of the result are meaningful.
TrackingEvaluation EvaluateImpacts(const MechanicalResult& run, double t0, double t_end,
                                   double horizon_tolerance = TrackingEvaluationOptions().horizon_tolerance);

/// d_ε of the scenario (MechanicalDistance): the model's ε, P* at the reference's impact
/// configuration q*.
MechanicalDistance DistanceOf(const MechanicalScenario& scenario);

/// True when the YAML text describes an n-DOF scenario (it has a top-level `model` key).
bool IsMechanicalScenario(const std::string& text);

/// Parses an n-DOF scenario with `overrides` applied (numbers for dotted keys, e.g.
/// {"gains.kp", 50} or {"x0.q.0", 0.3}). Relative paths (a URDF file) are resolved against
/// the directory of `source`. A model built by the caller (Python callables:
/// CallableMechanicalModel) is `given`; the file then says `model: {type: python}`.
/// @throws ScenarioFileError naming the source, line, key, value and rule.
MechanicalScenario LoadMechanicalScenario(const std::string& text, const std::string& source,
                                          const std::vector<ScenarioOverride>& overrides = {},
                                          std::shared_ptr<const MechanicalModel> given = nullptr);

}  // namespace hytrack
