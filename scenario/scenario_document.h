#pragma once

/// @file
/// Scenario files: a YAML description of a Scenario (plant, reference, controllers, initial
/// state, horizon, solver options), parsed with yaml-cpp; expressions are evaluated with muparser.
/// Every key and its default is listed in the README, section "Scenario files".

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hytrack/scenario/scenario.h"

namespace hytrack {

/// A rejected scenario file. what() is "SOURCE:LINE: key = value. Violated constraint: rule."
/// (or "SOURCE: ..." when the value was set on the command line, not in the file).
class ScenarioFileError : public std::invalid_argument {
 public:
  ScenarioFileError(const std::string& message, std::string key, int line)
      : std::invalid_argument(message), key_(std::move(key)), line_(line) {}
  /// The dotted key path, e.g. "plant.restitution"; empty for a syntax error.
  const std::string& key() const { return key_; }
  /// 1-based line in the file, or 0 when not from the file.
  int line() const { return line_; }

 private:
  std::string key_;
  int line_;
};

/// One value that replaces (or adds) a key of the document, e.g. {"gains.kp", 0.3} or
/// {"gains.P", 0, "synthesize"}. Keys are dotted paths through maps and, by a 0-based index,
/// lists ("x0.q.0"); "controllers.NAME.FIELD" (or controllers.K.FIELD) addresses the controller
/// named NAME, and "controllers.FIELD" every controller; "x1_0" and "x2_0" are the components of
/// a 1-DOF x0. The value is checked as the same value written in the file would be.
struct ScenarioOverride {
  ScenarioOverride() = default;
  ScenarioOverride(std::string k, double v) : key(std::move(k)), value(v) {}
  ScenarioOverride(std::string k, std::string word) : key(std::move(k)), text(std::move(word)) {}

  std::string key;
  double value = 0.0;
  /// A word instead of a number (e.g. "synthesize", "bdf", "analytic"); empty: `value`.
  std::string text;
};

/// A parsed scenario file that can be turned into Scenarios, with overrides applied (sweeps).
/// Build() creates new model objects every call, so Scenarios built from one document may run
/// concurrently (expressions are not thread-safe to share; see ExpressionForce). Build() itself
/// is not thread-safe; use Copy() per thread.
class ScenarioDocument {
 public:
  /// @throws ScenarioFileError when the file cannot be read or is not valid YAML.
  static ScenarioDocument FromFile(const std::string& path);
  /// `source` names the text in messages.
  /// @throws ScenarioFileError when `text` is not valid YAML.
  static ScenarioDocument FromText(const std::string& text, const std::string& source = "<text>");

  ScenarioDocument(ScenarioDocument&&) noexcept;
  ScenarioDocument& operator=(ScenarioDocument&&) noexcept;
  ~ScenarioDocument();

  /// The Scenario the document describes, with `overrides` applied first.
  /// @throws ScenarioFileError for an unknown key, a wrong type, an out-of-range value, an
  ///         expression that does not parse, or an override whose key cannot hold a number.
  Scenario Build(const std::vector<ScenarioOverride>& overrides = {}) const;
  /// The document's model alone, as Build() with `overrides` and then `reference: none` and
  /// `controllers: [none]`: for what needs only the model (an impact configuration sought for
  /// the reference's q_impact, which the reference could not be built without).
  Scenario BuildModelAlone(std::vector<ScenarioOverride> overrides = {}) const;

  /// The model a `model: {type: python}` file names, built by the caller (Python callables).
  void GiveModel(std::shared_ptr<const MechanicalModel> model);

  /// Makes `overrides` part of the document: every Build() (and every Copy()'s) applies them
  /// before its own, e.g. a sweep's fixed `--set gains.P=synthesize`.
  void Fix(const std::vector<ScenarioOverride>& overrides);

  /// The file name (or the name given to FromText()) used in messages.
  const std::string& source() const;

  /// An independent document parsed from the same text: yaml-cpp trees must not be read from
  /// two threads at once, so each sweep worker builds from its own copy.
  ScenarioDocument Copy() const;

 private:
  struct Impl;
  explicit ScenarioDocument(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Shorthand for ScenarioDocument::FromFile(path).Build().
Scenario LoadScenarioFile(const std::string& path);

}  // namespace hytrack
