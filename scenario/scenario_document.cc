#include "hytrack/scenario/scenario_document.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/expression_law.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/models/expression_force.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/validation.h"
#include "hytrack/models/paper_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/scenario_builder.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {

struct ScenarioDocument::Impl {
  std::string source;
  std::string text;
  YAML::Node root;
  std::vector<ScenarioOverride> fixed;  // applied by every Build() before its own
  std::shared_ptr<const MechanicalModel> model;  // GiveModel's
};

namespace {

using Reader = YamlReader;

// Applies one override to a clone of the document.
void ApplyOverride(YAML::Node& root, const ScenarioOverride& o, const std::string& source) {
  std::vector<std::string> parts;
  std::stringstream ss(o.key);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  const std::string value = o.text.empty() ? FormatShortest(o.value) : o.text;
  auto fail = [&](const std::string& rule) {
    throw ScenarioFileError(source + ": --set " + o.key + " = " + value +
                                ". Violated constraint: " + rule + ".",
                            o.key, 0);
  };
  if (parts.empty() || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    fail("a dotted key such as gains.kp");
  }
  if (!root.IsMap()) root.reset(YAML::Node(YAML::NodeType::Map));
  if (o.key == "x1_0" || o.key == "x2_0") {  // the components of x0, as the sweep names them
    YAML::Node x0 = root["x0"];
    if (!Reader::Present(x0)) {
      const State d = PaperExample().x0;
      root["x0"] = std::vector<std::string>{FormatShortest(d(0)), FormatShortest(d(1))};
      x0.reset(root["x0"]);
    }
    if (!x0.IsSequence() || x0.size() != 2) fail("x0 is a list [position, velocity] in the scenario");
    x0[o.key == "x1_0" ? 0 : 1] = value;
    return;
  }
  if (o.key == "controllers") {  // the whole list, as YAML text: [pd, {name: hybrid-pd, window: 0.1}]
    root["controllers"] = Reader(source).ControllerList(value);
    return;
  }
  YAML::Node parsed;
  try {
    parsed = Reader::OverrideValue(value);
  } catch (const YAML::Exception& e) {
    fail("a number, a word, or a YAML list or map (" + e.msg + ")");
  }
  if (parts[0] == "controllers") {
    if (parts.size() != 2 && parts.size() != 3) fail("controllers (a list), controllers.FIELD or controllers.NAME.FIELD");
    YAML::Node list = root["controllers"];
    if (!Reader::Present(list)) {
      // The scenario's default laws, by its form: pd, ideal, dissipative for the 1-DOF plant.
      list.reset(YAML::Node(YAML::NodeType::Sequence));
      const bool model_form = root["model"].IsDefined();
      for (const char* name : {"pd", "ideal", "dissipative"}) {
        list.push_back(name);
        if (model_form) break;
      }
      root["controllers"] = list;
    }
    if (list.IsSequence() && parts.size() == 3) {
      // controllers.K.FIELD: the K-th entry, as controllers.NAME.FIELD names it by its law.
      char* end = nullptr;
      const long k = std::strtol(parts[1].c_str(), &end, 10);
      if (*end == '\0' && k >= 0 && k < static_cast<long>(list.size())) parts[1] = Reader::EntryName(list[static_cast<std::size_t>(k)]);
    }
    if (!list.IsSequence()) fail("controllers is a list");
    bool found = false;
    for (std::size_t i = 0; i < list.size(); ++i) {
      YAML::Node c = list[i];
      const std::string name = Reader::EntryName(c);
      if (parts.size() == 3 && name != parts[1]) continue;
      if (c.IsScalar()) {
        YAML::Node m(YAML::NodeType::Map);
        m["name"] = name;
        list[i] = m;
        c.reset(list[i]);
      }
      c[parts.back()] = parsed;
      found = true;
    }
    if (!found) {
      std::string names;
      for (std::size_t i = 0; i < list.size(); ++i) names += (i ? ", " : "") + Reader::EntryName(list[i]);
      fail("'" + parts[1] + "' is an index of the list (0 to " + std::to_string(list.size()) +
           " - 1) or the name of a law in it (" + names + ")");
    }
    return;
  }
  // A dotted path through maps, and through lists by a 0-based index (x0.q.0).
  auto index = [&](const YAML::Node& list, const std::string& part) {
    char* end = nullptr;
    const long k = std::strtol(part.c_str(), &end, 10);
    if (*end != '\0' || part.empty() || k < 0 || k >= static_cast<long>(list.size())) {
      fail("'" + part + "' is an index of the list (0 to " + std::to_string(list.size()) + " - 1)");
    }
    return static_cast<std::size_t>(k);
  };
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = node.IsSequence() ? node[index(node, parts[i])] : node[parts[i]];
    if (!Reader::Present(next)) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[parts[i]]);
    }
    if (!next.IsMap() && !next.IsSequence()) {
      fail("'" + parts[i] + "' is a map or a list in the scenario (it is " + Reader::TextOf(next) + ")");
    }
    node.reset(next);
  }
  if (node.IsSequence()) {
    node[index(node, parts.back())] = parsed;
  } else {
    node[parts.back()] = parsed;
  }
}

}  // namespace

ScenarioDocument::ScenarioDocument(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ScenarioDocument::ScenarioDocument(ScenarioDocument&&) noexcept = default;
ScenarioDocument& ScenarioDocument::operator=(ScenarioDocument&&) noexcept = default;
ScenarioDocument::~ScenarioDocument() = default;

ScenarioDocument ScenarioDocument::FromFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioFileError(path + ": cannot be read (missing or not permitted)", "", 0);
  std::stringstream text;
  text << in.rdbuf();
  return FromText(text.str(), path);
}

ScenarioDocument ScenarioDocument::FromText(const std::string& text, const std::string& source) {
  auto impl = std::make_unique<Impl>();
  impl->source = source;
  impl->text = text;
  try {
    impl->root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ScenarioFileError(source + ":" + std::to_string(line) + ": not valid YAML: " + e.msg, "", line);
  }
  return ScenarioDocument(std::move(impl));
}

void ScenarioDocument::GiveModel(std::shared_ptr<const MechanicalModel> model) { impl_->model = std::move(model); }

Scenario ScenarioDocument::BuildModelAlone(std::vector<ScenarioOverride> overrides) const {
  overrides.emplace_back("reference", std::string("none"));
  overrides.emplace_back("controllers", std::string("[none]"));
  return Build(overrides);
}

Scenario ScenarioDocument::Build(const std::vector<ScenarioOverride>& overrides) const {
  YAML::Node root = overrides.empty() && impl_->fixed.empty() ? impl_->root : YAML::Clone(impl_->root);
  for (const ScenarioOverride& o : impl_->fixed) ApplyOverride(root, o, impl_->source);
  for (const ScenarioOverride& o : overrides) ApplyOverride(root, o, impl_->source);
  try {
    return BuildScenario(root, impl_->source, impl_->model);
  } catch (const ScenarioFileError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ScenarioFileError(impl_->source + ":" + std::to_string(line) + ": " + e.msg, "", line);
  } catch (const std::invalid_argument& e) {
    throw ScenarioFileError(impl_->source + ": " + e.what(), "", 0);
  }
}

const std::string& ScenarioDocument::source() const { return impl_->source; }

ScenarioDocument ScenarioDocument::Copy() const {
  ScenarioDocument copy = FromText(impl_->text, impl_->source);
  copy.impl_->fixed = impl_->fixed;
  copy.impl_->model = impl_->model;
  return copy;
}

void ScenarioDocument::Fix(const std::vector<ScenarioOverride>& overrides) {
  impl_->fixed.insert(impl_->fixed.end(), overrides.begin(), overrides.end());
}

Scenario LoadScenarioFile(const std::string& path) { return ScenarioDocument::FromFile(path).Build(); }

}  // namespace hytrack
