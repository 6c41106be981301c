#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/reference_spreading_law.h"
#include "hytrack/controllers/tracking_law.h"
#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// What a registered law is built from: the model it runs on, the gains, the configuration its
/// impact map is linearised at and, for reference spreading, its options.
struct LawSetup {
  std::shared_ptr<const MechanicalModel> model;
  /// K_p, K_d (n × n), P (2n × 2n) and the law's ε.
  ControllerGains gains;
  /// The reference's impact configuration q* (n entries; 0 for the 1-DOF plant, whose
  /// constraint is q = 0): laws (12) and [11] linearise the impact map there.
  Eigen::VectorXd q_impact;
  /// The options of "reference-spreading" and "hybrid-pd"; unset: ReferenceSpreadingPreset(name).
  std::optional<ReferenceSpreadingOptions> spreading;

  /// The setup of the 1-DOF plant `model` (q* = 0) with `gains`.
  static LawSetup OneDof(std::shared_ptr<const MechanicalModel> model, const ControllerGains& gains);
};

/// Laws selectable by name. A built-in law is one file pair plus one line in
/// controller_registry.cc; a program that links hytrack adds its own with Global().Register(),
/// and from then on scenarios, RunComparison, sweeps, the reports and figures and `--controllers`
/// know it by name (docs/guide/own-laws.md).
class ControllerRegistry {
 public:
  using Factory = std::function<std::shared_ptr<const TrackingLaw>(const LawSetup&)>;

  /// The registry every facility looks laws up in: the built-in laws "pd", "ideal",
  /// "dissipative", "dissipative-printed", "reference-spreading", "hybrid-pd", then those a
  /// program registered. Register before any
  /// run starts: lookups from running threads are not synchronised with registration.
  static const ControllerRegistry& BuiltIn() { return Global(); }
  /// The same registry, for Register().
  static ControllerRegistry& Global();

  /// @throws std::invalid_argument for an unknown name (the message lists the known ones) or
  ///         an invalid setup.
  std::shared_ptr<const TrackingLaw> Create(const std::string& name, const LawSetup& setup) const;

  /// True when `name` is registered.
  bool Contains(const std::string& name) const;
  /// Names in registration order.
  std::vector<std::string> Names() const;
  /// The names joined for messages: "pd, ideal, dissipative, dissipative-printed, …".
  std::string NameList() const;
  /// True when `name` is registered; otherwise false with
  /// "owner::field = 'name'. Violated constraint: one of <NameList()>." in *error.
  bool CheckName(const std::string& name, const char* owner, const char* field,
                 std::string* error) const;
  /// One-line description of a registered law.
  std::string Description(const std::string& name) const;

  /// Adds a law under `name`; its factory builds it from a scenario's setup (model, gains, q*).
  /// @throws std::invalid_argument when `name` is taken or empty, or the factory is empty.
  void Register(const std::string& name, std::string description, Factory factory);

 private:
  struct Entry {
    std::string name;
    std::string description;
    Factory factory;
  };
  const Entry* Find(const std::string& name) const;
  std::vector<Entry> entries_;
};

}  // namespace hytrack
