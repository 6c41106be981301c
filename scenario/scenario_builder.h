#pragma once

/// @file
/// (internal) The 1-DOF scenario file's keys: builds a Scenario from its YAML tree, every
/// problem a ScenarioFileError naming the key, its value, the rule and the line
/// (ScenarioDocument::Build applies the overrides first). The keys are listed in the README,
/// "Scenario files".

#include <string>

#include <yaml-cpp/yaml.h>

#include "hytrack/scenario/scenario.h"

namespace hytrack {

/// @throws ScenarioFileError
Scenario BuildScenario(const YAML::Node& root, const std::string& source);

}  // namespace hytrack
