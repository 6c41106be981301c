#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/tracking_controller.h"

namespace hytrack {

/// Controllers selectable by name. A built-in law is one file pair plus one line in
/// controller_registry.cc; a program that links hytrack adds its own with Global().Register(),
/// and from then on scenarios, RunComparison, sweeps, the reports and figures and `--controllers`
/// know it by name (docs/write-your-own-law.md).
class ControllerRegistry {
 public:
  using Factory = std::function<std::shared_ptr<const TrackingController>(const ControllerGains&)>;

  /// The registry every facility looks laws up in: the built-in laws "pd", "ideal",
  /// "dissipative", "dissipative-printed", "reference-spreading", "hybrid-pd", then those a
  /// program registered. Register before any
  /// run starts: lookups from running threads are not synchronised with registration.
  static const ControllerRegistry& BuiltIn() { return Global(); }
  /// The same registry, for Register().
  static ControllerRegistry& Global();

  /// @throws std::invalid_argument for an unknown name (the message lists the known ones) or
  ///         invalid gains.
  std::shared_ptr<const TrackingController> Create(const std::string& name,
                                                   const ControllerGains& gains) const;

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

  /// Adds a law under `name`; its factory builds it from a scenario's gains (k_p, k_d, P, ε).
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
