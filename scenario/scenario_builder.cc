#include "hytrack/scenario/scenario_builder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/expression_law.h"
#include "hytrack/controllers/theorem_two_conditions.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/spreading_reader.h"

namespace hytrack {
namespace {

// Note: yaml-cpp's Node::operator= writes through to the node referred to; rebinding a Node
// variable to another node is reset(). Every rebinding below uses reset().

bool IsIdentifier(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

}  // namespace

// Where each gain comes from: a value and the node (for the line) that set it.
struct ScenarioBuilder::GainSource {
  int n = 1;
  double kp_default = 0.2, kd_default = 0.4;
  bool synthesize_by_default = false;  // `model:` files synthesize P; `plant:` files take the paper's
  Eigen::MatrixXd m_star;              // M(q*) for the synthesis
  double restitution = 0.0;            // set by the caller: the model's ε
  YAML::Node kp_node, kd_node, restitution_node, p_node, q_node;
  std::string kp_key = "gains.kp", kd_key = "gains.kd", restitution_key = "gains.restitution", p_key = "gains.P",
              q_key = "gains.Q";

  // Takes the keys present in `f`; the others keep their current (inherited) value.
  void Read(const ScenarioBuilder& b, Fields& f) {
    if (f.Has("kp")) { kp_node.reset(f.Get("kp")); kp_key = f.Key("kp"); }
    if (f.Has("kd")) { kd_node.reset(f.Get("kd")); kd_key = f.Key("kd"); }
    if (f.Has("restitution")) {
      restitution_node.reset(f.Get("restitution"));
      restitution_key = f.Key("restitution");
      restitution = b.Number(restitution_node, restitution_key);
    }
    if (f.Has("P")) { p_node.reset(f.Get("P")); p_key = f.Key("P"); }
    if (f.Has("Q")) { q_node.reset(f.Get("Q")); q_key = f.Key("Q"); }
  }

  // The gains, with P given, synthesized from Q (default I/2: the paper's P at (0.2, 0.4)) for
  // AᵀP + PA = −Q ⊗ M*, or by default the paper's P (`plant:`) or the synthesized one (`model:`).
  ControllerGains Resolve(const ScenarioBuilder& b) const {
    ControllerGains g;
    g.kp = b.Gain(kp_node, kp_key, n, kp_default);
    g.kd = b.Gain(kd_node, kd_key, n, kd_default);
    g.restitution = restitution;
    g.P = Eigen::MatrixXd::Identity(2 * n, 2 * n);  // a valid P: a failure here is K_p, K_d or ε
    std::string error;
    if (!g.IsValid(&error)) {
      const std::string field = FieldOf(error);
      if (field == "kp" || (field == "kd" && n > 1 && error.find("kp, kd") != std::string::npos)) b.Relocate(error, kp_node, kp_key);
      if (field == "kd") b.Relocate(error, kd_node, kd_key);
      if (field == "restitution") b.Relocate(error, restitution_node, restitution_key);
      b.Relocate(error, kp_node, kp_key);
    }
    const bool given = Present(p_node) && !(p_node.IsScalar() && p_node.Scalar() == "synthesize");
    if (given) {
      g.P = b.Matrix(p_node, p_key, 2 * n);
    } else if (Present(p_node) || synthesize_by_default) {
      Eigen::Matrix2d Q = 0.5 * Eigen::Matrix2d::Identity();
      if (Present(q_node)) Q = b.Matrix(q_node, q_key, 2);
      try {
        g.P = SynthesizeLyapunovMatrix(g.kp, g.kd, m_star, Q);
      } catch (const std::invalid_argument& e) {
        b.Fail(Present(q_node) ? q_node : p_node, Present(q_node) ? q_key : p_key, Present(q_node) ? TextOf(q_node) : "synthesize",
               e.what());
      }
    } else {
      g.P = ControllerGains::PaperP();
    }
    if (!g.IsValid(&error)) b.Relocate(error, p_node, p_key);
    return g;
  }
};

// The implementation keys (top-level `implementation`, or a controller's own), like GainSource.
struct ScenarioBuilder::ImplementationSource {
  int n = 1, inputs = 1;
  ImplementationOptions options;
  std::map<std::string, YAML::Node> nodes;  // field → the node that set it
  std::map<std::string, std::string> keys;  // field → its dotted key

  void Read(const ScenarioBuilder& b, Fields& f) {
    for (const char* field : {"sample_period", "delay", "u_max", "noise_std", "seed"}) {
      if (!f.Has(field)) continue;
      nodes[field].reset(f.Get(field));
      keys[field] = f.Key(field);
    }
    if (nodes.count("sample_period")) options.sample_period = b.Number(nodes["sample_period"], keys["sample_period"]);
    if (nodes.count("delay")) options.delay = b.Number(nodes["delay"], keys["delay"]);
    if (nodes.count("u_max")) {
      // A number for every input, a list of one per input, or none.
      const YAML::Node& u = nodes["u_max"];
      if (u.IsScalar() && u.Scalar() == "none") {
        options.u_max.resize(0);
      } else {
        options.u_max = u.IsSequence() ? b.Vector(u, keys["u_max"], inputs)
                                       : Eigen::VectorXd::Constant(inputs, b.Number(u, keys["u_max"]));
      }
    }
    if (nodes.count("noise_std")) {
      // σ for all of (q, v), [σ_q, σ_v] for every coordinate, or 2n values.
      const YAML::Node& sigma = nodes["noise_std"];
      if (sigma.IsScalar()) {
        options.noise_std = Eigen::VectorXd::Constant(2 * n, b.Number(sigma, keys["noise_std"]));
      } else if (sigma.IsSequence() && sigma.size() == 2 && n != 1) {
        const Eigen::VectorXd qv = b.Vector(sigma, keys["noise_std"], 2);
        options.noise_std.resize(2 * n);
        options.noise_std << Eigen::VectorXd::Constant(n, qv(0)), Eigen::VectorXd::Constant(n, qv(1));
      } else {
        options.noise_std = b.Vector(sigma, keys["noise_std"], 2 * n);
      }
    }
    if (nodes.count("seed")) {
      const YAML::Node& s = nodes["seed"];
      const long seed = b.Integer(s, keys["seed"]);
      if (seed < 0) b.Fail(s, keys["seed"], s.Scalar(), "a non-negative integer");
      options.seed = static_cast<std::uint64_t>(seed);
    }
  }

  // The options, checked; a violation names the key and line that set the field.
  ImplementationOptions Resolve(const ScenarioBuilder& b, const YAML::Node& fallback, const std::string& fallback_key) const {
    std::string error;
    if (!options.IsValid(n, inputs, &error)) {
      const std::string field = FieldOf(error);
      const auto node = nodes.find(field);
      if (node != nodes.end()) b.Relocate(error, node->second, keys.at(field));
      b.Relocate(error, fallback, fallback_key);
    }
    return options;
  }
};

Scenario BuildScenario(const YAML::Node& root, const std::string& source, std::shared_ptr<const MechanicalModel> given) {
  return ScenarioBuilder(source, std::move(given)).Build(root);
}

void ScenarioBuilder::ReadConstants(Fields& top) {
  const YAML::Node node = top.Get("constants");
  Fields c(*this, node, "constants");
  if (!node.IsMap()) return;
  static const std::set<std::string> kReserved = {"t", "x1", "x2", "piece", "tau"};
  for (const auto& item : node) {
    const std::string name = item.first.Scalar();
    const std::string key = "constants." + name;
    if (!IsIdentifier(name)) Fail(item.first, key, "'" + name + "'", "an identifier");
    if (kReserved.count(name)) Fail(item.first, key, "'" + name + "'", "not one of t, x1, x2, piece, tau");
    constants_[name] = Number(item.second, key);
    c.Get(name);
  }
}

void ScenarioBuilder::ReadSolver(Fields& top, Scenario* s) {
  const YAML::Node solver_node = top.Get("solver");
  Fields solver(*this, solver_node, "solver");
  SimulatorOptions& o = s->solver;
  const std::string method = solver.Text("method", "adams");
  try {
    o.method = ParseIntegrationMethod(method);
  } catch (const std::invalid_argument&) {
    Fail(solver.Get("method"), "solver.method", "'" + method + "'", "one of adams, bdf, affine");
  }
  o.rtol = solver.Number("rtol", o.rtol);
  o.atol = solver.Number("atol", o.atol);
  o.max_step = solver.Number("max_step", o.max_step);
  o.min_step = solver.Number("min_step", o.min_step);
  o.output_dt = solver.Number("output_dt", 0.01);
  o.zeno_height = solver.Number("zeno_height", o.zeno_height);
  o.chattering_window = solver.Number("chattering_window", o.chattering_window);
  NoteDefault("solver.max_steps", FormatShortest(static_cast<double>(o.max_steps)));
  NoteDefault("solver.max_events", FormatShortest(static_cast<double>(o.max_events)));
  NoteDefault("solver.chattering_switches", std::to_string(o.chattering_switches));
  if (solver.Has("max_steps")) o.max_steps = Integer(solver.Get("max_steps"), "solver.max_steps");
  if (solver.Has("max_events")) o.max_events = Integer(solver.Get("max_events"), "solver.max_events");
  const std::string switching = solver.Text("switching", "filippov");
  try {
    o.switching = ParseSwitchingRule(switching);
  } catch (const std::invalid_argument&) {
    Fail(solver.Get("switching"), "solver.switching", "'" + switching + "'", "one of filippov, stop, smooth");
  }
  o.smoothing_width = solver.Number("smoothing_width", o.smoothing_width);
  o.sliding_stabilization = solver.Number("sliding_stabilization", o.sliding_stabilization);
  const std::string certify = solver.Text("certify_roots", "true");
  if (certify != "true" && certify != "false" && certify != "1" && certify != "0") {
    Fail(solver.Get("certify_roots"), "solver.certify_roots", "'" + certify + "'", "true or false (1 or 0 with --set)");
  }
  o.certify_roots = certify == "true" || certify == "1";
  if (solver.Has("chattering_switches")) {
    o.chattering_switches = static_cast<int>(Integer(solver.Get("chattering_switches"), "solver.chattering_switches"));
  }
  solver.Done();
  std::string error;
  if (!o.IsValid(&error)) {
    const std::string field = FieldOf(error);
    Relocate(error, solver.Get(field), "solver." + field);
  }
}

Scenario ScenarioBuilder::Build(const YAML::Node& root) {
  Scenario s;
  s.source = source();
  Fields top(*this, root, "");
  top.Get("description");
  if (Present(root) && root.IsMap() && Present(root["description"])) s.description = Text(root["description"], "description");
  ReadConstants(top);
  const bool model_form = Present(root) && root.IsMap() && root["model"].IsDefined();
  if (model_form) {
    if (root["plant"].IsDefined() || root["bouncing_ball"].IsDefined()) {
      const YAML::Node other = root["plant"].IsDefined() ? root["plant"] : root["bouncing_ball"];
      Fail(other, root["plant"].IsDefined() ? "plant" : "bouncing_ball", TextOf(other),
           "a scenario describes its model once: model (any n) or plant (the 1-DOF plant (1)), not both");
    }
    ReadModelSection(top, &s);
  } else {
    ReadPlantSection(top, &s);
  }
  // Unnamed: a file is named by its stem, the embedded example "paper", text "scenario".
  std::string unnamed = source() == "(embedded paper scenario)" ? "paper" : "scenario";
  if (!source().empty() && source()[0] != '(' && source()[0] != '<') {
    std::string stem = source().substr(source().find_last_of('/') + 1);
    stem = stem.substr(0, stem.find_last_of('.'));
    if (!stem.empty()) unnamed = stem;
  }
  s.name = top.Text("name", unnamed);
  ReadSolver(top, &s);
  const int n = s.num_dofs();

  // gains (shared defaults) and controllers
  const YAML::Node gains_node = top.Get("gains");
  Fields gains(*this, gains_node, "gains");
  GainSource defaults;
  defaults.n = n;
  defaults.restitution = s.model->restitution();
  if (model_form) {
    defaults.kp_default = 100.0;
    defaults.kd_default = 20.0;
    defaults.synthesize_by_default = true;
  }
  s.model->CalcMassMatrix(s.q_impact, &defaults.m_star);
  NoteDefault("gains.kp", FormatShortest(defaults.kp_default));
  NoteDefault("gains.kd", FormatShortest(defaults.kd_default));
  NoteDefault("gains.P", model_form ? "synthesize" : "[[1.25, 1.25], [1.25, 3.75]]");
  NoteDefault("gains.Q", "[[0.5, 0], [0, 0.5]]");
  defaults.Read(*this, gains);
  gains.Done();

  // implementation: shared by every law, overridable per controller like the gains.
  const YAML::Node implementation_node = top.Get("implementation");
  Fields implementation_fields(*this, implementation_node, "implementation");
  ImplementationSource implementation;
  implementation.n = n;
  implementation.inputs = s.model->num_inputs();
  for (const char* field : {"sample_period", "delay", "noise_std", "seed"}) NoteDefault(std::string("implementation.") + field, "0");
  NoteDefault("implementation.u_max", "none");
  implementation.Read(*this, implementation_fields);
  implementation_fields.Done();

  const YAML::Node list = top.Get("controllers");
  {
    std::string names;
    for (const std::string& name : s.DefaultControllerNames()) names += (names.empty() ? "" : ", ") + name;
    NoteDefault("controllers", "[" + names + "]");
  }
  if (Present(list)) {
    if (!list.IsSequence() || list.size() == 0) Fail(list, "controllers", TextOf(list), "a non-empty list of names or maps");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.controllers.push_back(ReadController(list[i], "controllers[" + std::to_string(i) + "]", defaults, implementation, s));
      for (std::size_t j = 0; j < i; ++j) {
        if (s.controllers[j].name == s.controllers.back().name) {
          Fail(list[i], "controllers[" + std::to_string(i) + "]", "'" + s.controllers.back().name + "'", "each law once");
        }
      }
    }
  } else {
    for (const std::string& name : s.DefaultControllerNames()) {
      s.controllers.push_back(ReadController(YAML::Node(name), "controllers", defaults, implementation, s));
    }
  }
  s.contact_stabilization = top.Number("contact_stabilization", s.contact_stabilization);

  // evaluation: the yardstick P of Theorem 2's V for every law.
  const YAML::Node eval_node = top.Get("evaluation");
  Fields eval(*this, eval_node, "evaluation");
  s.evaluation_P = defaults.Resolve(*this).P;
  if (eval.Has("P")) {
    const YAML::Node p = eval.Get("P");
    s.evaluation_P = p.IsScalar() && p.Scalar() == "synthesize" ? s.controllers.front().gains.P : Matrix(p, "evaluation.P", 2 * n);
    ControllerGains check = defaults.Resolve(*this);
    check.P = s.evaluation_P;
    std::string error;
    if (!check.IsValid(&error)) Relocate(error, p, "evaluation.P");
  }
  NoteDefault("evaluation.horizon_tolerance", FormatShortest(s.horizon_tolerance));
  NoteDefault("evaluation.P", "gains.P");
  if (eval.Has("horizon_tolerance")) {
    const YAML::Node h = eval.Get("horizon_tolerance");
    s.horizon_tolerance = Number(h, "evaluation.horizon_tolerance");
    if (s.horizon_tolerance < 0.0) Fail(h, "evaluation.horizon_tolerance", h.Scalar(), ">= 0");
  }
  eval.Done();
  top.Done();

  // Whole-problem checks (x0 and r0 on the right side of the constraint, t_end > t0, finite
  // states, the method for every law).
  std::string error;
  if (!s.IsValid(&error)) {
    const std::string field = FieldOf(error);
    if (field.rfind("r_q0", 0) == 0 || field.rfind("r_v0", 0) == 0) Relocate(error, r0_node_, r0_key_);
    if (field.rfind("q0", 0) == 0 || field.rfind("v0", 0) == 0) Relocate(error, x0_node_, x0_key_);
    if (field == "t_end" || field == "t0") Relocate(error, top.Get(field), field);
    if (field == "method") Relocate(error, root["solver"].IsDefined() ? root["solver"]["method"] : root, "solver.method");
    if (field == "contact_stabilization") Relocate(error, top.Get(field), field);
    if (field == "reference") Relocate(error, reference_node_, "reference");
    Relocate(error, root, "(scenario)");
  }
  return s;
}

// `type: expression`: switching functions and modes {signs, control} as muparser text.
std::shared_ptr<const ExpressionLawDefinition> ScenarioBuilder::ReadExpressionLaw(Fields& f, const YAML::Node& entry,
                                                                                 const std::string& key,
                                                                                 const std::string& name,
                                                                                 const YAML::Node& name_node) const {
  auto law = std::make_shared<ExpressionLawDefinition>();
  law->name = name;
  law->constants = constants_;
  const YAML::Node switching = f.Get("switching");
  if (Present(switching)) {
    if (!switching.IsSequence()) Fail(switching, key + ".switching", TextOf(switching), "a list of expressions");
    for (std::size_t i = 0; i < switching.size(); ++i) {
      law->switching.push_back(Text(switching[i], key + ".switching[" + std::to_string(i) + "]"));
    }
  }
  const YAML::Node modes = f.Get("modes");
  const YAML::Node control = f.Get("control");
  if (Present(control) && !Present(modes)) {
    // One mode: `control` alone (a law without switching functions).
    ExpressionLawDefinition::Mode entry;
    entry.signs.push_back(std::string(law->switching.size(), '*'));
    if (control.IsSequence()) {
      for (std::size_t k = 0; k < control.size(); ++k) entry.control.push_back(Text(control[k], key + ".control[" + std::to_string(k) + "]"));
    } else {
      entry.control.push_back(Text(control, key + ".control"));
    }
    law->modes.push_back(entry);
  } else {
    if (!Present(modes) || !modes.IsSequence() || modes.size() == 0) {
      Fail(Present(modes) ? modes : name_node, key + ".modes", TextOf(modes), "a list of {signs, control} (or a control alone)");
    }
    for (std::size_t m = 0; m < modes.size(); ++m) {
      const std::string mk = key + ".modes[" + std::to_string(m) + "]";
      Fields mode(*this, modes[m], mk);
      ExpressionLawDefinition::Mode entry;
      const YAML::Node signs = mode.Get("signs");
      if (Present(signs) && signs.IsSequence()) {
        for (std::size_t k = 0; k < signs.size(); ++k) entry.signs.push_back(Text(signs[k], mk + ".signs[" + std::to_string(k) + "]"));
      } else {
        entry.signs.push_back(Present(signs) ? Text(signs, mk + ".signs") : std::string());
      }
      if (!mode.Has("control")) Fail(modes[m], mk + ".control", "missing", "every mode has a control");
      const YAML::Node c = mode.Get("control");
      if (c.IsSequence()) {
        for (std::size_t k = 0; k < c.size(); ++k) entry.control.push_back(Text(c[k], mk + ".control[" + std::to_string(k) + "]"));
      } else {
        entry.control.push_back(Text(c, mk + ".control"));
      }
      mode.Done();
      law->modes.push_back(entry);
    }
  }
  f.Get("breakpoints");  // known keys of an expression law, read from the entry itself
  f.Get("period");
  law->breakpoints = Breakpoints(entry, key);
  std::string error;
  if (!law->IsValid(&error)) {
    // "law 'NAME': FIELD = VALUE. Violated constraint: RULE." names the key under this law.
    const std::string prefix = "law '" + name + "': ";
    std::string field, value, why;
    if (error.rfind(prefix, 0) == 0 && SplitViolation(error, &field, &value, &why)) {
      Fail(Present(modes) ? modes : control, key + "." + field.substr(prefix.size()), value, why + " in law '" + name + "'");
    }
    Fail(Present(modes) ? modes : control, key + ".modes", "law '" + name + "'", error);
  }
  return law;
}

ControllerSpec ScenarioBuilder::ReadController(const YAML::Node& node, const std::string& key, const GainSource& defaults,
                                               const ImplementationSource& implementation, const Scenario& s) const {
  ControllerSpec spec;
  GainSource own = defaults;
  ImplementationSource own_implementation = implementation;
  YAML::Node name_node = node;
  if (node.IsScalar()) {
    spec.name = node.Scalar();
  } else if (node.IsMap()) {
    Fields f(*this, node, key);
    if (!f.Has("name")) Fail(node, key + ".name", "missing", "every controller has a name");
    name_node.reset(f.Get("name"));
    spec.name = Text(name_node, key + ".name");
    own.Read(*this, f);
    own_implementation.Read(*this, f);
    if (IsReferenceSpreadingName(spec.name)) {
      for (const std::string& k : SpreadingKeys()) f.Get(k);  // known keys of this law
      spec.spreading = ReadSpreadingOptions(*this, node, key, spec.name);
    }
    if (f.Has("type")) {
      const YAML::Node type = f.Get("type");
      if (Text(type, key + ".type") != "expression") {
        Fail(type, key + ".type", TextOf(type), "expression (or no type: a registered law)");
      }
      spec.expression = ReadExpressionLaw(f, node, key, spec.name, name_node);
    }
    f.Done();
  } else {
    Fail(node, key, TextOf(node), "a controller name or a map with 'name'");
  }
  const ControllerRegistry& registry = ControllerRegistry::BuiltIn();
  const std::string known = registry.NameList() + ", " + kNoLaw;
  if (spec.expression) {
    if (registry.Contains(spec.name) || spec.name == kNoLaw) {
      Fail(name_node, key + ".name", "'" + spec.name + "'", "an expression law has a name of its own, not one of " + known);
    }
  } else if (!registry.Contains(spec.name) && spec.name != kNoLaw) {
    Fail(name_node, key + (node.IsMap() ? ".name" : ""), "'" + spec.name + "'", "one of " + known);
  }
  spec.gains = own.Resolve(*this);
  spec.implementation = own_implementation.Resolve(*this, node, key);
  // The law itself: an expression parses every expression now; every law is built once so that
  // a law that tracks a reference in a scenario without one is refused here, naming it.
  std::shared_ptr<const TrackingLaw> law;
  try {
    law = MakeLaw(spec, s.SetupFor(spec));
  } catch (const std::invalid_argument& e) {
    Fail(node, key, "law '" + spec.name + "'", e.what());
  }
  if (law && law->NeedsReference() && !s.reference) {
    Fail(name_node, key + (node.IsMap() ? ".name" : ""), "'" + spec.name + "'",
         "a law that reads only t, q and v (" + std::string(kNoLaw) +
             ", or an expression law without r_*) when the scenario has no reference: add reference: to track one");
  }
  return spec;
}

}  // namespace hytrack
