#include "hytrack/controllers/controller_registry.h"

#include "hytrack/models/validation.h"

#include <stdexcept>
#include <utility>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/reference_spreading_law.h"

namespace hytrack {

LawSetup LawSetup::OneDof(std::shared_ptr<const MechanicalModel> model, const ControllerGains& gains) {
  LawSetup setup;
  setup.model = std::move(model);
  setup.gains = gains;
  setup.q_impact = Eigen::VectorXd::Zero(1);
  return setup;
}

namespace {

std::shared_ptr<const TrackingLaw> MakeSwitchingLaw(const LawSetup& s, const std::string& name, double restitution,
                                                    ModeBFeedforward mode_b) {
  if (!s.model) throw std::invalid_argument("law '" + name + "': LawSetup::model = null. Violated constraint: a model.");
  ControllerGains gains = s.gains;
  gains.restitution = restitution;
  ThrowIfInvalid(gains);
  return std::make_shared<DissipativeTrackingLaw>(gains, ImpactLinearization::At(*s.model, s.q_impact), name, mode_b);
}

std::shared_ptr<const TrackingLaw> MakeSpreadingLaw(const LawSetup& s, const std::string& name) {
  return std::make_shared<ReferenceSpreadingLaw>(s.gains, s.spreading ? *s.spreading : ReferenceSpreadingPreset(name),
                                                 name);
}

}  // namespace

ControllerRegistry& ControllerRegistry::Global() {
  static ControllerRegistry registry = [] {
    ControllerRegistry r;
    r.Register("pd", "Euclidean PD baseline on x - r (computed torque), no switching", [](const LawSetup& s) {
      ThrowIfInvalid(s.gains);
      return std::make_shared<ComputedTorquePd>(s.gains);
    });
    r.Register("ideal", "law of [11] for eps = 1: (12) with eps = 1 whatever the plant's eps",
               [](const LawSetup& s) {  // Remark 1
                 return MakeSwitchingLaw(s, "ideal", 1.0, ModeBFeedforward::kCorrected);
               });
    r.Register("dissipative", "law (12) with the corrected mode-b feedforward (docs/deviations.md)", [](const LawSetup& s) {
      return MakeSwitchingLaw(s, "dissipative", s.gains.restitution, ModeBFeedforward::kCorrected);
    });
    r.Register("dissipative-printed", "law (12) exactly as printed (mode-b feedforward -(u_ff+f))",
               [](const LawSetup& s) {
                 return MakeSwitchingLaw(s, "dissipative-printed", s.gains.restitution, ModeBFeedforward::kPrinted);
               });
    r.Register("reference-spreading",
               "reference spreading: PD on the extended reference of the plant's detected "
               "contact state, interim mode (ante feedforward, no velocity feedback)",
               [](const LawSetup& s) { return MakeSpreadingLaw(s, "reference-spreading"); });
    r.Register("hybrid-pd",
               "hybrid PD with acceleration feedforward: the error switches at the detected "
               "plant impact (reference spreading without the interim mode)",
               [](const LawSetup& s) { return MakeSpreadingLaw(s, "hybrid-pd"); });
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

std::shared_ptr<const TrackingLaw> ControllerRegistry::Create(const std::string& name,
                                                               const LawSetup& setup) const {
  const Entry* e = Find(name);
  if (e == nullptr) {
    std::string known;
    for (const Entry& k : entries_) known += (known.empty() ? "" : ", ") + k.name;
    throw std::invalid_argument("controller = '" + name +
                                "'. Violated constraint: controller is one of " + known + ".");
  }
  return e->factory(setup);
}

}  // namespace hytrack
