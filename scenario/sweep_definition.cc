#include "hytrack/scenario/sweep_definition.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "hytrack/models/validation.h"

#ifndef HYTRACK_VERSION_STRING
#define HYTRACK_VERSION_STRING "unknown"
#endif

namespace hytrack {
namespace {

constexpr const char* kFormat = "hytrack sweep definition 1";

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ",") + i;
  return s.empty() ? "(none)" : s;
}

bool AsNumber(const std::string& text, double* value) {
  try {
    std::size_t used = 0;
    *value = std::stod(text, &used);
    return used == text.size();
  } catch (const std::exception&) {
    return false;
  }
}

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "(absent)";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// The first key path at which two YAML trees differ, or "". Scalars that are both numbers are
// compared as numbers.
std::string FirstDifference(const YAML::Node& a, const YAML::Node& b, const std::string& path,
                            std::string* was, std::string* now) {
  const bool a_empty = !a.IsDefined() || a.IsNull();
  const bool b_empty = !b.IsDefined() || b.IsNull();
  if (a_empty && b_empty) return "";
  auto differ = [&](const std::string& at) {
    *was = Describe(a);
    *now = Describe(b);
    return at.empty() ? std::string("(the whole scenario)") : at;
  };
  if (a_empty != b_empty || a.Type() != b.Type()) return differ(path);
  if (a.IsScalar()) {
    double x = 0.0, y = 0.0;
    if (AsNumber(a.Scalar(), &x) && AsNumber(b.Scalar(), &y)) return x == y ? "" : differ(path);
    return a.Scalar() == b.Scalar() ? "" : differ(path);
  }
  if (a.IsSequence()) {
    const std::size_t n = std::max(a.size(), b.size());
    for (std::size_t i = 0; i < n; ++i) {
      const std::string at = path + "." + std::to_string(i);
      const YAML::Node x = i < a.size() ? a[i] : YAML::Node();
      const YAML::Node y = i < b.size() ? b[i] : YAML::Node();
      const std::string d = FirstDifference(x, y, at, was, now);
      if (!d.empty()) return d;
    }
    return "";
  }
  std::set<std::string> keys;
  for (const auto& kv : a) keys.insert(kv.first.as<std::string>());
  for (const auto& kv : b) keys.insert(kv.first.as<std::string>());
  for (const std::string& k : keys) {
    const std::string d = FirstDifference(a[k], b[k], path.empty() ? k : path + "." + k, was, now);
    if (!d.empty()) return d;
  }
  return "";
}

YAML::Node LoadOrThrow(const std::string& text, const std::string& where) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where + ": not YAML (" + e.what() + ")");
  }
}

}  // namespace

const char* HytrackVersion() { return HYTRACK_VERSION_STRING; }

std::string FormatAxis(const SweepAxis& a) {
  if (a.n == 1) return a.key + "=" + FormatShortest(a.lo);
  return a.key + "=" + FormatShortest(a.lo) + ":" + FormatShortest(a.hi) + ":" + std::to_string(a.n);
}

long SweepDefinition::Points() const {
  long points = 1;
  for (const SweepAxis& a : axes) points *= a.n;
  return points;
}

long SweepDefinition::PartPoints() const {
  const long points = Points();
  const long first = part - 1;
  return first < points ? (points - first + parts - 1) / parts : 0;
}

std::vector<double> SweepDefinition::Values(long p) const { return GridValues(axes, p); }

std::string SweepDefinition::Serialize() const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kFormat;
  e << YAML::Key << "hytrack_version" << YAML::Value << version;
  e << YAML::Key << "kind" << YAML::Value << kind;
  e << YAML::Key << "scenario_file" << YAML::Value << YAML::DoubleQuoted << scenario_file;
  e << YAML::Key << "axes" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const SweepAxis& a : axes) e << FormatAxis(a);
  e << YAML::EndSeq;
  e << YAML::Key << "fixed" << YAML::Value << YAML::Flow << fixed;
  e << YAML::Key << "controllers" << YAML::Value << YAML::Flow << controllers;
  e << YAML::Key << "method" << YAML::Value << YAML::DoubleQuoted << method;
  e << YAML::Key << "part" << YAML::Value << std::to_string(part) + "/" + std::to_string(parts);
  e << YAML::Key << "points" << YAML::Value << Points();
  e << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << scenario;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

SweepDefinition SweepDefinition::Parse(const std::string& text, const std::string& where) {
  const YAML::Node n = LoadOrThrow(text, where);
  auto field = [&](const char* key) {
    if (!n.IsMap() || !n[key]) throw std::invalid_argument(where + ": the field '" + key + "' is missing");
    return n[key];
  };
  SweepDefinition d;
  try {
    if (field("format").as<std::string>() != kFormat) {
      throw std::invalid_argument(where + ": format = '" + field("format").as<std::string>() +
                                  "'. Violated constraint: '" + kFormat + "'.");
    }
    d.version = field("hytrack_version").as<std::string>();
    d.kind = field("kind").as<std::string>();
    d.scenario_file = field("scenario_file").as<std::string>();
    for (const YAML::Node& a : field("axes")) d.axes.push_back(SweepAxis::Parse(a.as<std::string>()));
    d.fixed = field("fixed").as<std::vector<std::string>>();
    d.controllers = field("controllers").as<std::vector<std::string>>();
    d.method = field("method").as<std::string>();
    const std::string part = field("part").as<std::string>();
    const std::size_t slash = part.find('/');
    if (slash == std::string::npos) throw std::invalid_argument(where + ": part = '" + part + "'. Violated constraint: K/N.");
    d.part = std::stoi(part.substr(0, slash));
    d.parts = std::stoi(part.substr(slash + 1));
    if (d.parts < 1 || d.part < 1 || d.part > d.parts) {
      throw std::invalid_argument(where + ": part = '" + part + "'. Violated constraint: 1 <= K <= N.");
    }
    d.scenario = field("scenario").as<std::string>();
    if (field("points").as<long>() != d.Points()) {
      throw std::invalid_argument(where + ": points = " + field("points").as<std::string>() +
                                  ". Violated constraint: the product of the axes' N, " + std::to_string(d.Points()) + ".");
    }
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return d;
}

std::string SweepDefinition::Difference(const SweepDefinition& now, bool compare_part) const {
  auto text = [](const std::string& field, const std::string& was, const std::string& is) {
    return field + ": " + (was.empty() ? "''" : was) + ", now " + (is.empty() ? "''" : is);
  };
  if (version != now.version) return text("hytrack_version", version, now.version);
  if (kind != now.kind) return text("kind", kind, now.kind);
  std::string was, is;
  const std::string key = FirstDifference(LoadOrThrow(scenario, "the recorded scenario"),
                                          LoadOrThrow(now.scenario, "the scenario"), "", &was, &is);
  if (!key.empty()) return text("scenario key " + key, was, is);
  if (axes.size() != now.axes.size()) {
    std::vector<std::string> a, b;
    for (const SweepAxis& x : axes) a.push_back(FormatAxis(x));
    for (const SweepAxis& x : now.axes) b.push_back(FormatAxis(x));
    return text("axes", Join(a), Join(b));
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (FormatAxis(axes[i]) != FormatAxis(now.axes[i])) {
      return text("axis " + std::to_string(i + 1), FormatAxis(axes[i]), FormatAxis(now.axes[i]));
    }
  }
  if (fixed != now.fixed) return text("--set (fixed)", Join(fixed), Join(now.fixed));
  if (controllers != now.controllers) return text("controllers", Join(controllers), Join(now.controllers));
  if (method != now.method) return text("method", method, now.method);
  if (compare_part && (part != now.part || parts != now.parts)) {
    return text("part", std::to_string(part) + "/" + std::to_string(parts),
                std::to_string(now.part) + "/" + std::to_string(now.parts));
  }
  return "";
}

}  // namespace hytrack
