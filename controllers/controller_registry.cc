#include "hytrack/controllers/controller_registry.h"

#include "hytrack/models/validation.h"

#include <stdexcept>
#include <utility>

#include "hytrack/controllers/dissipative_tracking_controller.h"
#include "hytrack/controllers/pd_controller.h"
#include "hytrack/controllers/reference_spreading_law.h"

namespace hytrack {

ControllerRegistry& ControllerRegistry::Global() {
  static ControllerRegistry registry = [] {
    ControllerRegistry r;
    r.Register("pd", "Euclidean PD baseline on x - r, no switching",
               [](const ControllerGains& g) { return std::make_shared<PdController>(g); });
    r.Register("ideal", "law of [11] for eps = 1: (12) with eps = 1 whatever the plant's eps",
               [](const ControllerGains& g) {
                 ControllerGains ideal = g;
                 ideal.restitution = 1.0;  // Remark 1
                 return std::make_shared<DissipativeTrackingController>(ideal, "ideal");
               });
    r.Register("dissipative", "law (12) with the corrected mode-b feedforward (see README)",
               [](const ControllerGains& g) {
                 return std::make_shared<DissipativeTrackingController>(g, "dissipative");
               });
    r.Register("dissipative-printed", "law (12) exactly as printed (mode-b feedforward -(u_ff+f))",
               [](const ControllerGains& g) {
                 return std::make_shared<DissipativeTrackingController>(
                     g, "dissipative-printed", ModeBFeedforward::kPrinted);
               });
    r.Register("reference-spreading",
               "reference spreading: PD on the extended reference of the plant's detected "
               "contact state, interim mode (ante feedforward, no velocity feedback)",
               [](const ControllerGains& g) {
                 return std::make_shared<ReferenceSpreadingLaw>(
                     g, ReferenceSpreadingPreset("reference-spreading"), "reference-spreading");
               });
    r.Register("hybrid-pd",
               "hybrid PD with acceleration feedforward: the error switches at the detected "
               "plant impact (reference spreading without the interim mode)",
               [](const ControllerGains& g) {
                 return std::make_shared<ReferenceSpreadingLaw>(
                     g, ReferenceSpreadingPreset("hybrid-pd"), "hybrid-pd");
               });
    return r;
  }();
  return registry;
}

void ControllerRegistry::Register(const std::string& name, std::string description,
                                  Factory factory) {
  if (name.empty() || !factory) {
    throw std::invalid_argument("ControllerRegistry::Register: a law needs a name and a factory");
  }
  if (Contains(name)) throw std::invalid_argument("controller '" + name + "' is registered twice");
  entries_.push_back({name, std::move(description), std::move(factory)});
}

const ControllerRegistry::Entry* ControllerRegistry::Find(const std::string& name) const {
  for (const Entry& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

bool ControllerRegistry::Contains(const std::string& name) const { return Find(name) != nullptr; }

std::vector<std::string> ControllerRegistry::Names() const {
  std::vector<std::string> names;
  for (const Entry& e : entries_) names.push_back(e.name);
  return names;
}

std::string ControllerRegistry::NameList() const {
  std::string list;
  for (const Entry& e : entries_) list += (list.empty() ? "" : ", ") + e.name;
  return list;
}

bool ControllerRegistry::CheckName(const std::string& name, const char* owner, const char* field,
                                   std::string* error) const {
  return Contains(name) || Violation(owner, field, "'" + name + "'", "one of " + NameList(), error);
}

std::string ControllerRegistry::Description(const std::string& name) const {
  const Entry* e = Find(name);
  return e != nullptr ? e->description : std::string();
}

std::shared_ptr<const TrackingController> ControllerRegistry::Create(
    const std::string& name, const ControllerGains& gains) const {
  const Entry* e = Find(name);
  if (e == nullptr) {
    std::string known;
    for (const Entry& k : entries_) known += (known.empty() ? "" : ", ") + k.name;
    throw std::invalid_argument("controller = '" + name +
                                "'. Violated constraint: controller is one of " + known + ".");
  }
  return e->factory(gains);
}

}  // namespace hytrack
