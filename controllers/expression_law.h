#pragma once

/// @file
/// A tracking law written as muparser expressions in a scenario file (`type: expression`), so
/// that a variant can be tried without compiling.
///
/// Variables in every expression: t, r1, r2, x1, x2; f_r = f(t, r), f_x = f(t, x), u_ff; the
/// Lyapunov functions (11) Va, Vb, Vc with the controller's P and ε; kp, kd, eps; and the
/// scenario's constants. Switching functions must be smooth; each mode has one or more sign
/// patterns, one character per switching function ('+': s_i ≥ 0, '-': s_i < 0, '*': either),
/// and a control. The first mode with a matching pattern is the mode. Law (12) written this way is
/// examples/scenarios/expression-law.yaml.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_controller.h"

namespace mu {
class Parser;
}

namespace hytrack {

struct ExpressionLawDefinition {
  struct Mode {
    std::vector<std::string> signs;  ///< patterns: one of '+', '-', '*' per switching function
    std::string control;  ///< u [m/s^2]
  };
  std::string name;
  std::vector<std::string> switching;
  std::vector<Mode> modes;
  std::map<std::string, double> constants;

  /// A name, at least one mode, every sign pattern of the right length and alphabet, every
  /// combination of signs covered by some mode (so that the law always has a mode), at most 12
  /// switching functions. Messages name the law: "law 'my-law': modes[1].signs = '+-'. …".
  bool IsValid(std::string* error) const;
};

/// Not thread-safe (muparser evaluates through mutable state): build one per concurrent run, as
/// Scenario::MakeProblem does.
class ExpressionLaw final : public TrackingController {
 public:
  /// @throws std::invalid_argument when the definition is not valid, an expression does not parse
  ///         (muparser's message, naming the law and the expression), or the gains are invalid.
  ExpressionLaw(std::shared_ptr<const ExpressionLawDefinition> definition,
                const ControllerGains& gains);
  ~ExpressionLaw() override;
  ExpressionLaw(const ExpressionLaw&) = delete;
  ExpressionLaw& operator=(const ExpressionLaw&) = delete;

  std::string Name() const override { return definition_->name; }
  double Restitution() const override { return gains_.restitution; }
  int NumSwitchingFunctions() const override { return static_cast<int>(switching_.size()); }
  void SwitchingFunctions(double t, const State& r, const State& x, double* s) const override;
  int ModeFromSigns(const int* signs) const override;
  /// @throws std::runtime_error naming the law when `mode` is out of range or u is not finite.
  double Control(double t, const State& r, const State& x, const ModelTerms& terms,
                 int mode) const override;

 private:
  void Bind(double t, const State& r, const State& x, const ModelTerms* terms) const;
  std::unique_ptr<mu::Parser> MakeParser(const std::string& expression, const std::string& where) const;

  std::shared_ptr<const ExpressionLawDefinition> definition_;
  ControllerGains gains_;
  std::vector<std::unique_ptr<mu::Parser>> switching_;
  std::vector<std::unique_ptr<mu::Parser>> controls_;
  // Bound to the parsers' variables; written before each evaluation.
  mutable double t_ = 0, r1_ = 0, r2_ = 0, x1_ = 0, x2_ = 0, f_r_ = 0, f_x_ = 0, u_ff_ = 0;
  mutable double va_ = 0, vb_ = 0, vc_ = 0;
  double kp_ = 0, kd_ = 0, eps_ = 0;
};

}  // namespace hytrack
