#include "hytrack/scenario/spreading_reader.h"

#include <stdexcept>

namespace hytrack {

const std::set<std::string>& SpreadingKeys() {
  static const std::set<std::string> keys = {"interim", "detection_delay", "window", "window_fraction", "extension"};
  return keys;
}

ReferenceSpreadingOptions ReadSpreadingOptions(const YamlReader& reader, const YAML::Node& entry,
                                               const std::string& key, const std::string& name) {
  ReferenceSpreadingOptions o = ReferenceSpreadingPreset(name);
  if (const YAML::Node n = entry["interim"]; YamlReader::Present(n)) {
    const std::string text = reader.Text(n, key + ".interim");
    if (text != "true" && text != "false" && text != "1" && text != "0") {
      reader.Fail(n, key + ".interim", text, "true or false");
    }
    o.interim = text == "true" || text == "1";
  }
  o.detection_delay = reader.Number(entry, "detection_delay", key, o.detection_delay);
  o.extension.window = reader.Number(entry, "window", key, o.extension.window);
  o.extension.window_fraction = reader.Number(entry, "window_fraction", key, o.extension.window_fraction);
  if (const YAML::Node n = entry["extension"]; YamlReader::Present(n)) {
    const std::string text = reader.Text(n, key + ".extension");
    try {
      o.extension.source = ParseExtensionSource(text);
    } catch (const std::invalid_argument&) {
      reader.Fail(n, key + ".extension", text, "one of auto, integrated, analytic");
    }
  }
  std::string error;
  if (!o.IsValid(&error)) {
    const std::string field = YamlReader::FieldOf(error);
    reader.Relocate(error, entry[field], key + "." + field);
  }
  return o;
}

}  // namespace hytrack
