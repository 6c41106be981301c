#pragma once

/// @file
/// A tracking law written as muparser expressions in a scenario file (`type: expression`), for
/// a model of any n, so that a law or a variant can be tried without compiling.
///
/// Variables in every expression: t; the plant's q1…qn, v1…vn; the reference's r_q1…r_qn,
/// r_v1…r_vn and its acceleration r_a1…r_an; the model's terms at the plant M\<i\>_\<j\> (and
/// M\<i\>\<j\> for n ≤ 9) and h1…hn; kp, kd, eps (the gains, when K_p and K_d are multiples of I);
/// and the scenario's constants. For n = 1 also the paper's names: x1 = q1, x2 = v1, r1 = r_q1,
/// r2 = r_v1, f_x = f(t, x) = −h1, f_r = f(t, r), u_ff = r̈ − f(t, r), and the Lyapunov
/// functions (11) Va, Vb, Vc with the law's P and ε. Switching functions must be smooth; each
/// mode has one or more sign patterns, one character per switching function ('+': s_i ≥ 0,
/// '-': s_i < 0, '*': either), and a control: one expression per input (a single expression for
/// one input). The first mode with a matching pattern is the mode. A law that reads no r_*
/// (nor r1, r2, f_r, u_ff, Va, Vb, Vc) runs without a reference. Law (12) written this way is
/// examples/scenarios/expression-law.yaml.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_law.h"
#include "hytrack/models/expression_force.h"

namespace mu {
class Parser;
}

namespace hytrack {

struct ExpressionLawDefinition {
  struct Mode {
    std::vector<std::string> signs;    ///< patterns: one of '+', '-', '*' per switching function
    std::vector<std::string> control;  ///< u, one expression per input
  };
  std::string name;
  std::vector<std::string> switching;
  std::vector<Mode> modes;
  std::map<std::string, double> constants;
  /// Times at which the law jumps in t (a push that starts at t = 2), as a force's
  /// breakpoints; the simulator stops there (TrackingLaw::NextBreakpoint).
  BreakpointSchedule breakpoints;

  /// A name, at least one mode, every sign pattern of the right length and alphabet, every
  /// combination of signs covered by some mode (so that the law always has a mode), at most 12
  /// switching functions, the same number of control expressions in every mode, and a valid
  /// breakpoint schedule. Messages name the law: "law 'my-law': modes[1].signs = '+-'. …".
  bool IsValid(std::string* error) const;
};

/// Not thread-safe (muparser evaluates through mutable state): build one per concurrent run, as
/// Scenario::MakeProblem does.
class ExpressionLaw final : public TrackingLaw {
 public:
  /// `n` DOF and `num_inputs` inputs of the model it runs on.
  /// @throws std::invalid_argument when the definition is not valid, an expression does not
  ///         parse or reads an unknown name (muparser's message, naming the law and the
  ///         expression), a mode's control has not one expression per input, or the gains are
  ///         invalid.
  ExpressionLaw(std::shared_ptr<const ExpressionLawDefinition> definition, const ControllerGains& gains, int n,
                int num_inputs);
  ~ExpressionLaw() override;
  ExpressionLaw(const ExpressionLaw&) = delete;
  ExpressionLaw& operator=(const ExpressionLaw&) = delete;

  std::string Name() const override { return definition_->name; }
  double Restitution() const override { return gains_.restitution; }
  bool NeedsReference() const override { return needs_reference_; }
  int NumSwitchingFunctions() const override { return static_cast<int>(switching_.size()); }
  void SwitchingFunctions(const LawInput& in, double* s) const override;
  int ModeFromSigns(const int* signs) const override;
  /// @throws std::runtime_error naming the law when `mode` is out of range or u is not finite.
  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override;
  double NextBreakpoint(double t) const override;

  /// The variable names an expression of a law for n DOF may read (for messages).
  static std::string VariableList(int n);

 private:
  struct Variables;
  void Bind(const LawInput& in, bool control) const;
  std::unique_ptr<mu::Parser> MakeParser(const std::string& expression, const std::string& where);

  std::shared_ptr<const ExpressionLawDefinition> definition_;
  ControllerGains gains_;
  int n_, m_;
  std::unique_ptr<Variables> vars_;
  std::vector<std::unique_ptr<mu::Parser>> switching_;
  std::vector<std::vector<std::unique_ptr<mu::Parser>>> controls_;
  bool needs_reference_ = false;
  bool reads_reference_force_ = false;  // f_r or u_ff: h(t, r) is computed for them
};

}  // namespace hytrack
