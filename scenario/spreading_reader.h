#pragma once

/// @file
/// The options of reference spreading and the hybrid PD in a controller entry of a scenario
/// file, 1-DOF and n-DOF alike.

#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {

/// The keys a spreading law's entry may have besides its name: interim, detection_delay,
/// window, window_fraction, extension.
const std::set<std::string>& SpreadingKeys();

/// The options in the controller entry `entry` (a map, at `key`) of law `name`, on its preset
/// (ReferenceSpreadingPreset): `interim` true or false (also 1 or 0, as --set writes numbers),
/// `detection_delay`, `window`, `window_fraction` as numbers, `extension` as auto, integrated or
/// analytic. The caller has checked which keys the entry may have.
/// @throws ScenarioFileError naming the key, its value and the rule.
ReferenceSpreadingOptions ReadSpreadingOptions(const YamlReader& reader, const YAML::Node& entry,
                                               const std::string& key, const std::string& name);

}  // namespace hytrack
