#pragma once

/// @file
/// The forces of a 1-DOF scenario file: `plant.force` and `reference.feedforward`.

#include <map>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "hytrack/models/force.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {

/// The force at `node` (key `key`): a number (a constant force), an expression text, or a map
/// with `type` standard (constant, stiffness, rest_position, damping, amplitude, frequency,
/// phase), expression (`expression`, `breakpoints`, `period`), zero, or, for a feedforward u_ff
/// only, bouncing_ball (the paper's (14) with `ball`'s parameters). A feedforward may not depend
/// on the state. `constants` are the names usable in expressions.
/// @throws ScenarioFileError naming the key, its value and the rule.
std::shared_ptr<const Force> ReadForce(const YamlReader& reader, const YAML::Node& node, const std::string& key,
                                       bool feedforward, const BouncingBallParameters& ball,
                                       const std::map<std::string, double>& constants);

}  // namespace hytrack
