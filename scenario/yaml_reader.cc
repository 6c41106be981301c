#include "hytrack/scenario/yaml_reader.h"

#include <cctype>

#include <cmath>
#include <sstream>
#include <utility>

#include "hytrack/models/validation.h"
#include "hytrack/scenario/scenario_document.h"

namespace hytrack {

void YamlReader::Fail(const YAML::Node& node, const std::string& key, const std::string& value,
                      const std::string& rule) const {
  const int line = LineOf(node);
  std::ostringstream m;
  m << source_ << ":";
  if (line > 0) m << line << ":";
  // One full stop: the rule's own, if it ends in one.
  m << " " << key << " = " << value << ". Violated constraint: " << rule
    << (!rule.empty() && rule.back() == '.' ? "" : ".");
  if (line == 0 && Present(node)) m << " (set on the command line)";
  throw ScenarioFileError(m.str(), key, line);
}

void YamlReader::Relocate(const std::string& message, const YAML::Node& node,
                          const std::string& key) const {
  std::string field, value, why;
  if (SplitViolation(message, &field, &value, &why) && field.find("::") != std::string::npos) {
    Fail(node, key, value, why);
  }
  Fail(node, key, TextOf(node), message);
}

double YamlReader::Number(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) Fail(node, key, TextOf(node), "a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) Fail(node, key, TextOf(node), "a number");
  if (!std::isfinite(value)) Fail(node, key, node.Scalar(), "finite");
  return value;
}

namespace {

thread_local KeyRecord* current_record = nullptr;

void Record(const std::string& key, const std::string& fallback) {
  if (current_record != nullptr) current_record->Add(key, fallback == "nan" ? "" : fallback);
}

std::string Dotted(const std::string& prefix, const std::string& key) { return prefix.empty() ? key : prefix + "." + key; }

}  // namespace

void KeyRecord::Add(const std::string& key, const std::string& fallback) {
  for (Entry& e : entries) {
    if (e.key != key) continue;
    if (e.fallback.empty()) e.fallback = fallback;
    return;
  }
  entries.push_back({key, fallback});
}

void YamlReader::NoteDefault(const std::string& key, const std::string& value) { Record(key, value); }

ScopedKeyRecord::ScopedKeyRecord(KeyRecord* record) : previous_(current_record) { current_record = record; }
ScopedKeyRecord::~ScopedKeyRecord() { current_record = previous_; }

double YamlReader::Number(const YAML::Node& map, const char* field, const std::string& prefix,
                          double fallback) const {
  Record(Dotted(prefix, field), FormatShortest(fallback));
  if (!map.IsDefined() || !map.IsMap()) return fallback;
  const YAML::Node n = map[field];
  return Present(n) ? Number(n, prefix.empty() ? field : prefix + "." + field) : fallback;
}

namespace {

// A copy of `node` without marks, so that messages say "(set on the command line)", not a line.
YAML::Node Unmarked(const YAML::Node& node) {
  if (node.IsScalar()) return YAML::Node(node.Scalar());
  YAML::Node copy(node.Type());
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) copy.push_back(Unmarked(item));
  } else if (node.IsMap()) {
    for (const auto& kv : node) copy[kv.first.Scalar()] = Unmarked(kv.second);
  }
  return copy;
}

}  // namespace

YAML::Node YamlReader::OverrideValue(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{')) return Unmarked(YAML::Load(text));
  return YAML::Node(text);
}

std::string YamlReader::EntryName(const YAML::Node& entry) {
  if (entry.IsScalar()) return entry.Scalar();
  if (entry.IsMap() && entry["name"] && entry["name"].IsScalar()) return entry["name"].Scalar();
  return "";
}

YAML::Node YamlReader::ControllerList(const std::string& text) const {
  YAML::Node list;
  try {
    list = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioFileError(source_ + ": --set controllers = " + text + ". Violated constraint: a YAML list (" + e.msg + ").",
                            "controllers", 0);
  }
  if (!list.IsSequence() || list.size() == 0) {
    throw ScenarioFileError(source_ + ": --set controllers = " + text +
                                ". Violated constraint: a non-empty list of laws, [pd, {name: hybrid-pd, detection_delay: 0.01}].",
                            "controllers", 0);
  }
  return Unmarked(list);
}

std::string YamlReader::FieldOf(const std::string& message) {
  const std::size_t scope = message.find("::");
  if (scope == std::string::npos) return "";
  std::size_t end = scope + 2;
  while (end < message.size() && (std::isalnum(static_cast<unsigned char>(message[end])) || message[end] == '_')) ++end;
  return message.substr(scope + 2, end - scope - 2);
}

long YamlReader::Integer(const YAML::Node& node, const std::string& key) const {
  const double v = Number(node, key);
  if (v != std::floor(v) || std::fabs(v) > 9.0e15) Fail(node, key, node.Scalar(), "an integer");
  return static_cast<long>(v);
}

Eigen::VectorXd YamlReader::Vector(const YAML::Node& node, const std::string& key, int n) const {
  if (!node.IsSequence() || (n >= 0 && static_cast<int>(node.size()) != n)) {
    std::string rule = n >= 0 ? "a list of " + std::to_string(n) + (n == 1 ? " number" : " numbers") +
                                    " for the model's n = " + std::to_string(n)
                              : "a list of numbers";
    if (node.IsSequence()) rule += " (it has " + std::to_string(node.size()) + ")";
    Fail(node, key, TextOf(node), rule);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
  for (std::size_t i = 0; i < node.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) = Number(node[i], key + "[" + std::to_string(i) + "]");
  }
  return v;
}

Eigen::MatrixXd YamlReader::Matrix(const YAML::Node& node, const std::string& key, int n) const {
  const bool rows_ok = node.IsSequence() && node.size() > 0 && (n < 0 || static_cast<int>(node.size()) == n);
  if (!rows_ok) {
    Fail(node, key, TextOf(node),
         n >= 0 ? "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix (a list of rows) for the model's n = " +
                      std::to_string(n)
                : "a square matrix (a list of rows)");
  }
  const int rows = static_cast<int>(node.size());
  Eigen::MatrixXd m(rows, rows);
  for (int i = 0; i < rows; ++i) {
    const YAML::Node row = node[static_cast<std::size_t>(i)];
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    if (!row.IsSequence() || static_cast<int>(row.size()) != rows) {
      Fail(row, row_key, TextOf(row), "a row of " + std::to_string(rows) + " numbers (a " + std::to_string(rows) +
                                          " x " + std::to_string(rows) + " matrix)");
    }
    for (int j = 0; j < rows; ++j) m(i, j) = Number(row[static_cast<std::size_t>(j)], row_key + "[" + std::to_string(j) + "]");
  }
  return m;
}

Eigen::MatrixXd YamlReader::Gain(const YAML::Node& node, const std::string& key, int n, double fallback) const {
  if (!Present(node)) return fallback * Eigen::MatrixXd::Identity(n, n);
  if (node.IsScalar()) return Number(node, key) * Eigen::MatrixXd::Identity(n, n);
  if (node.IsSequence() && node.size() > 0 && node[0].IsScalar()) {
    if (static_cast<int>(node.size()) != n) {
      Fail(node, key, TextOf(node),
           "a number, a list of n numbers (the diagonal) or an n x n matrix, for the model's n = " +
               std::to_string(n) + " (it has " + std::to_string(node.size()) + " entries)");
    }
    return Vector(node, key, n).asDiagonal();
  }
  return Matrix(node, key, n);
}

BreakpointSchedule YamlReader::Breakpoints(const YAML::Node& map, const std::string& prefix) const {
  BreakpointSchedule schedule;
  if (!Present(map) || !map.IsMap()) return schedule;
  const std::string key = prefix.empty() ? "breakpoints" : prefix + ".breakpoints";
  const YAML::Node times = map["breakpoints"];
  if (Present(times)) {
    if (!times.IsSequence()) Fail(times, key, TextOf(times), "a list of times");
    for (std::size_t i = 0; i < times.size(); ++i) schedule.times.push_back(Number(times[i], key + "[" + std::to_string(i) + "]"));
  }
  schedule.period = Number(map, "period", prefix, 0.0);
  std::string error;
  if (!schedule.IsValid(&error)) {
    const bool period = FieldOf(error) == "period";
    Relocate(error, map[period ? "period" : "breakpoints"], prefix.empty() ? (period ? "period" : "breakpoints")
                                                                          : prefix + (period ? ".period" : ".breakpoints"));
  }
  return schedule;
}

std::string YamlReader::Text(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) Fail(node, key, TextOf(node), "a string");
  return node.Scalar();
}

void YamlReader::Keys(const YAML::Node& map, const std::string& key,
                      const std::set<std::string>& known) const {
  for (const std::string& k : known) Record(Dotted(key, k), "");
  if (!Present(map)) return;
  if (!map.IsMap()) Fail(map, key.empty() ? "(document)" : key, TextOf(map), "a map of keys");
  for (const auto& item : map) {
    const std::string k = item.first.Scalar();
    if (known.count(k) == 0) {
      Fail(item.first, key.empty() ? k : key + "." + k, "(unknown key)",
           "one of " + Join(std::vector<std::string>(known.begin(), known.end())));
    }
  }
}

int YamlReader::LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

std::string YamlReader::TextOf(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.good() ? out.c_str() : (node.IsSequence() ? "a list" : "a map");
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

std::string YamlReader::Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

YamlReader::Fields::Fields(const YamlReader& reader, const YAML::Node& node, std::string path)
    : reader_(reader), node_(node), path_(std::move(path)) {
  if (Present(node_) && !node_.IsMap()) {
    reader_.Fail(node_, path_.empty() ? "(document)" : path_, TextOf(node_), "a map of keys");
  }
}

YAML::Node YamlReader::Fields::Get(const std::string& key) {
  known_.insert(key);
  Record(Key(key), "");
  if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = node_;  // the const operator[] never inserts
  const YAML::Node n = map[key];
  return n.IsDefined() ? n : YAML::Node(YAML::NodeType::Undefined);
}

double YamlReader::Fields::Number(const std::string& key, double fallback) {
  Record(Key(key), FormatShortest(fallback));
  const YAML::Node n = Get(key);
  return Present(n) ? reader_.Number(n, Key(key)) : fallback;
}

std::string YamlReader::Fields::Text(const std::string& key, const std::string& fallback) {
  Record(Key(key), fallback);
  const YAML::Node n = Get(key);
  return Present(n) ? reader_.Text(n, Key(key)) : fallback;
}

void YamlReader::Fields::Done() const {
  if (!node_.IsDefined() || !node_.IsMap()) return;
  for (const auto& item : node_) {
    const std::string key = item.first.Scalar();
    if (known_.count(key) == 0) {
      reader_.Fail(item.first, Key(key), TextOf(item.second),
                   "a known key (" + Join(std::vector<std::string>(known_.begin(), known_.end())) + ")");
    }
  }
}

}  // namespace hytrack
