#pragma once

/// @file
/// (internal) The scenario file's keys: builds a Scenario from its YAML tree, every problem a
/// ScenarioFileError naming the key, its value, the rule and the line (ScenarioDocument::Build
/// applies the overrides first). A file describes the model in one of two ways: `plant:` (the
/// 1-DOF plant (1) with its force, and the reference of Section V or another closed form and
/// feedforward; scenario_plant_section.cc) or `model:` (a model of any n and, optionally, a
/// generated periodic reference; scenario_model_section.cc). Everything else (solver, gains,
/// implementation, controllers, evaluation) is one set of keys (scenario_builder.cc). The keys
/// are listed in the README, "Scenario files".

#include <map>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "hytrack/scenario/scenario.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {

/// @throws ScenarioFileError. `given` is a model built by the caller (Python callables), which
/// the file names as `model: {type: python}`.
Scenario BuildScenario(const YAML::Node& root, const std::string& source,
                       std::shared_ptr<const MechanicalModel> given = nullptr);

/// The builder's state shared by its sections.
class ScenarioBuilder : public YamlReader {
 public:
  ScenarioBuilder(const std::string& source, std::shared_ptr<const MechanicalModel> given)
      : YamlReader(source), given_(std::move(given)) {}

  Scenario Build(const YAML::Node& root);

  /// `plant:`, `bouncing_ball:`, the 1-DOF `reference:` and `x0: [x1, x2]`.
  void ReadPlantSection(Fields& top, Scenario* s);
  /// `model:`, the generated `reference:` (optional) and `x0: {q, v}`.
  void ReadModelSection(Fields& top, Scenario* s);

  const std::map<std::string, double>& constants() const { return constants_; }

 private:
  struct GainSource;
  struct ImplementationSource;

  void ReadConstants(Fields& top);
  void ReadSolver(Fields& top, Scenario* s);
  std::shared_ptr<const ExpressionLawDefinition> ReadExpressionLaw(Fields& f, const YAML::Node& entry, const std::string& key,
                                                                  const std::string& name,
                                                                  const YAML::Node& name_node) const;
  ControllerSpec ReadController(const YAML::Node& node, const std::string& key, const GainSource& defaults,
                                const ImplementationSource& implementation, const Scenario& s) const;

  std::shared_ptr<const MechanicalModel> given_;
  std::map<std::string, double> constants_;
  // Where the sections put the nodes that later rules name (r0, x0 …).
  YAML::Node x0_node_, r0_node_, reference_node_;
  std::string x0_key_ = "x0", r0_key_ = "reference.r0";
};

}  // namespace hytrack
