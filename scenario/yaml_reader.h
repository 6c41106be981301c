#pragma once

/// @file
/// Reading scenario YAML with one kind of message: "SOURCE:LINE: key = value. Violated
/// constraint: rule." (a ScenarioFileError), and the record of the keys a reading accepts.

#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "hytrack/models/expression_force.h"

namespace hytrack {

/// The keys a scenario reading accepts, in the order it asks for them, each with the value it
/// uses when the key is absent ("" when it has none, or when it is derived from other keys).
/// While a ScopedKeyRecord is alive on a thread, every YamlReader on that thread records into it.
struct KeyRecord {
  struct Entry {
    std::string key;
    std::string fallback;
  };
  std::vector<Entry> entries;

  /// Adds `key` (once; a later fallback fills an empty one).
  void Add(const std::string& key, const std::string& fallback);
};

/// Makes `record` the current thread's record for its lifetime.
class ScopedKeyRecord {
 public:
  explicit ScopedKeyRecord(KeyRecord* record);
  ~ScopedKeyRecord();
  ScopedKeyRecord(const ScopedKeyRecord&) = delete;
  ScopedKeyRecord& operator=(const ScopedKeyRecord&) = delete;

 private:
  KeyRecord* previous_;
};

class YamlReader {
 public:
  /// `source` names the file (or "(embedded paper scenario)") in every message.
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  /// @throws ScenarioFileError "SOURCE:LINE: key = value. Violated constraint: rule." (the line
  ///         of `node`; "(set on the command line)" for a value --set wrote).
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key, const std::string& value,
                         const std::string& rule) const;
  /// Rewrites a library message "Owner::field = value. Violated constraint: rule." so that it
  /// names `key` and the line of `node` instead of the C++ field; other messages are the rule.
  [[noreturn]] void Relocate(const std::string& message, const YAML::Node& node,
                             const std::string& key) const;

  /// A finite number.
  double Number(const YAML::Node& node, const std::string& key) const;
  /// map[field] as a number (key "prefix.field"), or `fallback` when absent or null.
  double Number(const YAML::Node& map, const char* field, const std::string& prefix,
                double fallback) const;
  /// An integer-valued number.
  long Integer(const YAML::Node& node, const std::string& key) const;
  /// A scalar's text.
  std::string Text(const YAML::Node& node, const std::string& key) const;
  /// A list of numbers; of `n` entries when n ≥ 0 (the rule names n as "for the model's n").
  Eigen::VectorXd Vector(const YAML::Node& node, const std::string& key, int n) const;
  /// An n × n matrix as a list of rows (any square matrix when n < 0).
  Eigen::MatrixXd Matrix(const YAML::Node& node, const std::string& key, int n) const;
  /// A gain for n DOF: a number k (k I), a list of n numbers (the diagonal) or an n × n matrix;
  /// `fallback` I when absent.
  Eigen::MatrixXd Gain(const YAML::Node& node, const std::string& key, int n, double fallback) const;
  /// The breakpoints of `map` (keys `breakpoints`, a list of times, and `period`) at `prefix`.
  BreakpointSchedule Breakpoints(const YAML::Node& map, const std::string& prefix) const;
  /// Records, for the current KeyRecord, that `key` falls back on `value` when it is absent.
  static void NoteDefault(const std::string& key, const std::string& value);
  /// Every key of the map `map` (at `key`; "" for the document) is one of `known`.
  void Keys(const YAML::Node& map, const std::string& key, const std::set<std::string>& known) const;
  /// The value of `--set controllers=…` (or Python's controllers=): a YAML list of law names
  /// and maps, "[pd, {name: hybrid-pd, detection_delay: 0.01}]", that replaces the scenario's.
  /// @throws ScenarioFileError when the text is not YAML or not a non-empty list.
  YAML::Node ControllerList(const std::string& text) const;

  /// A node that holds a value (yaml-cpp's default-constructed node is a defined null).
  static bool Present(const YAML::Node& node) { return node.IsDefined() && !node.IsNull(); }
  /// The 1-based line of a node, 0 when it has none (written by --set).
  static int LineOf(const YAML::Node& node);
  /// An override's value as a node without marks (so that its messages say "set on the command
  /// line"): a YAML flow list or map ("[[1, 0], [0, 1]]", "{q: [0, 1]}") parsed, any other text
  /// the scalar. @throws YAML::Exception for a malformed flow list or map.
  static YAML::Node OverrideValue(const std::string& text);
  /// A value as written: 'scalar', or a list or map in flow style cut at 80 characters.
  static std::string TextOf(const YAML::Node& node);
  /// The law's name of a `controllers:` entry: the entry itself (`pd`) or its `name:`; "" for
  /// anything else.
  static std::string EntryName(const YAML::Node& entry);
  /// "a, b, c".
  static std::string Join(const std::vector<std::string>& items);
  /// The C++ field a library message names: "Owner::field = …" or "Owner::field[0] = …" →
  /// "field"; "" for another message.
  static std::string FieldOf(const std::string& message);

  /// The keys of one map at `path`: Get() marks a key as known, Done() rejects the others.
  class Fields {
   public:
    /// @throws ScenarioFileError when `node` is present and not a map.
    Fields(const YamlReader& reader, const YAML::Node& node, std::string path);
    /// "path.key".
    std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    /// The key's node (undefined when absent); the key is known from now on.
    YAML::Node Get(const std::string& key);
    bool Has(const std::string& key) { return Present(Get(key)); }
    double Number(const std::string& key, double fallback);
    std::string Text(const std::string& key, const std::string& fallback);
    /// @throws ScenarioFileError naming the first key not asked for, and the known ones.
    void Done() const;

   private:
    const YamlReader& reader_;
    YAML::Node node_;
    std::string path_;
    std::set<std::string> known_;
  };

 private:
  std::string source_;
};

}  // namespace hytrack
