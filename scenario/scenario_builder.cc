#include "hytrack/scenario/scenario_builder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/expression_law.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/models/expression_force.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/paper_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/force_reader.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/spreading_reader.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {
namespace {

// Note: yaml-cpp's Node::operator= writes through to the node referred to; rebinding a Node
// variable to another node is reset(). Every rebinding below uses reset().

bool IsIdentifier(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// Builds a Scenario from the YAML tree and turns every problem into a ScenarioFileError that
// names the key, its value, the rule and the line.
class Builder : public YamlReader {
 public:
  explicit Builder(const std::string& source) : YamlReader(source) {}

  State Pair(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 2) {
      Fail(node, key, TextOf(node),
           node.IsSequence() ? "a list of 2 numbers [position, velocity] (it has " + std::to_string(node.size()) + ")"
                             : "a list of 2 numbers [position, velocity]");
    }
    return State(Number(node[0], key + "[0]"), Number(node[1], key + "[1]"));
  }

  Eigen::Matrix2d Matrix(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 2 || !node[0].IsSequence() || node[0].size() != 2 ||
        !node[1].IsSequence() || node[1].size() != 2) {
      Fail(node, key, TextOf(node), "a 2x2 matrix [[a, b], [c, d]]");
    }
    Eigen::Matrix2d m;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        m(i, j) = Number(node[i][j], key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
    }
    return m;
  }

  Scenario Build(const YAML::Node& root) {
    Scenario s;
    const PaperExample paper;
    Fields top(*this, root, "");
    s.name = top.Text("name", "paper");
    top.Get("description");

    // constants: names usable in every expression.
    {
      const YAML::Node node = top.Get("constants");
      Fields c(*this, node, "constants");
      if (node.IsMap()) {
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
    }

    // plant
    const YAML::Node plant_node = top.Get("plant");
    Fields plant(*this, plant_node, "plant");
    const double restitution = plant.Number("restitution", paper.ball.restitution);
    std::string error;
    // Plant's own rule, checked now because the bouncing ball's ε defaults to it.
    if (!CheckInHalfOpen("Plant", "restitution", restitution, 0.0, 1.0, &error)) {
      Relocate(error, plant.Get("restitution"), "plant.restitution");
    }

    // bouncing_ball: the parameters of the built-in example pieces (Section V).
    const YAML::Node ball_node = top.Get("bouncing_ball");
    Fields ball_fields(*this, ball_node, "bouncing_ball");
    BouncingBallParameters ball;
    ball.gravity = ball_fields.Number("gravity", paper.ball.gravity);
    ball.restitution = ball_fields.Number("restitution", restitution);
    ball.launch_speed = ball_fields.Number("launch_speed", paper.ball.launch_speed);
    ball_fields.Done();
    if (!ball.IsValid(&error)) Relocate(error, ball_node, "bouncing_ball");

    std::shared_ptr<const Force> force;
    if (plant.Has("force")) {
      force = ReadForce(*this, plant.Get("force"), "plant.force", /*feedforward=*/false, ball, constants_);
    } else {
      force = std::make_shared<StandardForce>(StandardForce::Gravity(ball.gravity));
    }
    plant.Done();
    s.plant = std::make_shared<Plant>(force, restitution);
    s.bouncing_ball = ball;

    // reference
    const YAML::Node ref_node = top.Get("reference");
    Fields ref(*this, ref_node, "reference");
    std::string feedforward_type = "bouncing_ball";
    if (ref.Has("feedforward")) {
      const YAML::Node ff = ref.Get("feedforward");
      const YAML::Node type = ff.IsMap() ? ff["type"] : YAML::Node(YAML::NodeType::Undefined);
      feedforward_type = type.IsDefined() && type.IsScalar() ? type.Scalar() : "expression";
      s.feedforward = ReadForce(*this, ff, "reference.feedforward", /*feedforward=*/true, ball, constants_);
    } else {
      s.feedforward = std::make_shared<PaperFeedforward>(ball);
    }
    const std::string closed_form =
        ref.Text("closed_form", feedforward_type == "bouncing_ball" ? "bouncing_ball" : "none");
    if (closed_form == "bouncing_ball") {
      s.closed_form_reference = std::make_shared<PaperReference>(ball);
    } else if (closed_form != "none") {
      Fail(ref.Get("closed_form"), "reference.closed_form", "'" + closed_form + "'",
           "one of none, bouncing_ball");
    }
    // A hand-written u_ff with closed_form: bouncing_ball is allowed: `hytrack check` compares
    // the integrated reference with (15).
    const std::string source = ref.Text("source", "integrated");
    try {
      s.reference_source = ParseReferenceSource(source);
    } catch (const std::invalid_argument&) {
      Fail(ref.Get("source"), "reference.source", "'" + source + "'", "one of integrated, analytic");
    }
    if (s.reference_source == ReferenceSource::kClosedForm && !s.closed_form_reference) {
      Fail(ref.Get("source"), "reference.source", "'analytic'",
           "a closed form is given (reference.closed_form: bouncing_ball)");
    }
    s.t0 = top.Number("t0", 0.0);
    if (ref.Has("r0")) {
      s.r0 = Pair(ref.Get("r0"), "reference.r0");
    } else if (s.closed_form_reference) {
      s.r0 = s.closed_form_reference->Evaluate(s.t0, s.closed_form_reference->IntervalAt(s.t0));
    } else {
      Fail(ref_node, "reference.r0", "missing", "given when there is no closed-form reference");
    }
    ref.Done();

    s.x0 = top.Has("x0") ? Pair(top.Get("x0"), "x0") : paper.x0;
    s.t_end = top.Number("t_end", paper.t_end);

    // solver
    const YAML::Node solver_node = top.Get("solver");
    Fields solver(*this, solver_node, "solver");
    SimulatorOptions& o = s.solver;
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
    if (solver.Has("max_steps")) o.max_steps = Integer(solver.Get("max_steps"), "solver.max_steps");
    if (solver.Has("max_events")) o.max_events = Integer(solver.Get("max_events"), "solver.max_events");
    const std::string switching = solver.Text("switching", "filippov");
    try {
      o.switching = ParseSwitchingRule(switching);
    } catch (const std::invalid_argument&) {
      Fail(solver.Get("switching"), "solver.switching", "'" + switching + "'",
           "one of filippov, stop, smooth");
    }
    o.smoothing_width = solver.Number("smoothing_width", o.smoothing_width);
    o.sliding_stabilization = solver.Number("sliding_stabilization", o.sliding_stabilization);
    const std::string certify = solver.Text("certify_roots", "true");
    if (certify != "true" && certify != "false" && certify != "1" && certify != "0") {
      Fail(solver.Get("certify_roots"), "solver.certify_roots", "'" + certify + "'",
           "true or false (1 or 0 with --set)");
    }
    o.certify_roots = certify == "true" || certify == "1";
    if (solver.Has("chattering_switches")) {
      o.chattering_switches =
          static_cast<int>(Integer(solver.Get("chattering_switches"), "solver.chattering_switches"));
    }
    solver.Done();
    if (!o.IsValid(&error)) {
      const std::string field = FieldOf(error);
      Relocate(error, solver.Get(field), "solver." + field);
    }

    // gains (shared defaults) and controllers
    const YAML::Node gains_node = top.Get("gains");
    Fields gains(*this, gains_node, "gains");
    GainSource defaults;
    defaults.restitution = restitution;
    defaults.Read(*this, gains);
    gains.Done();

    // implementation: shared by every law, overridable per controller like the gains.
    const YAML::Node implementation_node = top.Get("implementation");
    Fields implementation_fields(*this, implementation_node, "implementation");
    ImplementationSource implementation;
    implementation.Read(*this, implementation_fields);
    implementation_fields.Done();

    const YAML::Node list = top.Get("controllers");
    if (Present(list)) {
      if (!list.IsSequence() || list.size() == 0) {
        Fail(list, "controllers", TextOf(list), "a non-empty list of names or maps");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        s.controllers.push_back(MakeController(list[i], "controllers[" + std::to_string(i) + "]",
                                               defaults, implementation));
      }
    } else {
      for (const std::string& name : Scenario::DefaultControllerNames()) {
        s.controllers.push_back(
            MakeController(YAML::Node(name), "controllers", defaults, implementation));
      }
    }

    // evaluation: the yardstick P of Theorem 2's V for every controller.
    const YAML::Node eval_node = top.Get("evaluation");
    Fields eval(*this, eval_node, "evaluation");
    s.evaluation_P = defaults.Resolve(*this).P;
    if (eval.Has("P")) {
      const YAML::Node p = eval.Get("P");
      s.evaluation_P = p.IsScalar() && p.Scalar() == "synthesize"
                           ? s.controllers.front().gains.P
                           : Matrix(p, "evaluation.P");
      ControllerGains check;
      check.P = s.evaluation_P;
      if (!check.IsValid(&error)) Relocate(error, p, "evaluation.P");
    }
    if (eval.Has("horizon_tolerance")) {
      const YAML::Node h = eval.Get("horizon_tolerance");
      s.horizon_tolerance = Number(h, "evaluation.horizon_tolerance");
      if (s.horizon_tolerance < 0.0) Fail(h, "evaluation.horizon_tolerance", h.Scalar(), ">= 0");
    }
    eval.Done();
    top.Done();

    // Whole-problem checks (x0 and r0 in C ∪ D, t_end > t0, finite states).
    if (!s.IsValid(&error)) {
      const std::string field = FieldOf(error);
      if (field.rfind("r0", 0) == 0) Relocate(error, ref.Get("r0"), "reference.r0");
      if (field.rfind("x0", 0) == 0) Relocate(error, top.Get("x0"), "x0");
      if (field == "t_end" || field == "t0") Relocate(error, top.Get(field), field);
      if (field == "solver") Relocate(error, solver.Get("method"), "solver.method");  // method: affine
      Relocate(error, root, "(scenario)");
    }
    return s;
  }

 private:
  // Where each gain comes from: a value and the node (for the line) that set it.
  struct GainSource {
    double kp = ControllerGains().kp, kd = ControllerGains().kd;
    double restitution = 0.0;  // set by the caller: the plant's ε
    YAML::Node kp_node, kd_node, restitution_node, p_node, q_node;
    std::string kp_key = "gains.kp", kd_key = "gains.kd", restitution_key = "gains.restitution",
                p_key = "gains.P", q_key = "gains.Q";

    // Takes the keys present in `f`; the others keep their current (inherited) value.
    void Read(const Builder& b, Fields& f) {
      if (f.Has("kp")) { kp_node.reset(f.Get("kp")); kp_key = f.Key("kp"); kp = b.Number(kp_node, kp_key); }
      if (f.Has("kd")) { kd_node.reset(f.Get("kd")); kd_key = f.Key("kd"); kd = b.Number(kd_node, kd_key); }
      if (f.Has("restitution")) {
        restitution_node.reset(f.Get("restitution"));
        restitution_key = f.Key("restitution");
        restitution = b.Number(restitution_node, restitution_key);
      }
      if (f.Has("P")) { p_node.reset(f.Get("P")); p_key = f.Key("P"); }
      if (f.Has("Q")) { q_node.reset(f.Get("Q")); q_key = f.Key("Q"); }
    }

    // The gains, with P given, synthesized from Q (default I/2: the paper's P at (0.2, 0.4)) or
    // the paper's P by default.
    ControllerGains Resolve(const Builder& b) const {
      ControllerGains g;  // P is still the default (valid) one: a failure here is kp, kd or ε
      g.kp = kp;
      g.kd = kd;
      g.restitution = restitution;
      std::string error;
      if (!g.IsValid(&error)) {
        const std::string field = FieldOf(error);
        if (field == "kp") b.Relocate(error, kp_node, kp_key);
        if (field == "kd") b.Relocate(error, kd_node, kd_key);
        if (field == "restitution") b.Relocate(error, restitution_node, restitution_key);
      }
      const bool synthesize = Present(p_node) && p_node.IsScalar() && p_node.Scalar() == "synthesize";
      if (synthesize) {
        Eigen::Matrix2d Q = 0.5 * Eigen::Matrix2d::Identity();
        if (Present(q_node)) Q = b.Matrix(q_node, q_key);
        try {
          g.P = SynthesizeLyapunovMatrix(g.kp, g.kd, Q);
        } catch (const std::invalid_argument& e) {
          b.Fail(Present(q_node) ? q_node : p_node, q_key, "the given Q", e.what());
        }
      } else if (Present(p_node)) {
        g.P = b.Matrix(p_node, p_key);
      }
      if (!g.IsValid(&error)) b.Relocate(error, p_node, p_key);
      return g;
    }
  };

  // The implementation keys (top-level `implementation`, or a controller's own), like GainSource.
  struct ImplementationSource {
    ImplementationOptions options;
    std::map<std::string, YAML::Node> nodes;  // field → the node that set it
    std::map<std::string, std::string> keys;  // field → its dotted key

    void Read(const Builder& b, Fields& f) {
      for (const char* field : {"sample_period", "delay", "u_max", "noise_std", "seed"}) {
        if (!f.Has(field)) continue;
        nodes[field].reset(f.Get(field));
        keys[field] = f.Key(field);
      }
      if (nodes.count("sample_period")) options.sample_period = b.Number(nodes["sample_period"], keys["sample_period"]);
      if (nodes.count("delay")) options.delay = b.Number(nodes["delay"], keys["delay"]);
      if (nodes.count("u_max")) {
        const YAML::Node& n = nodes["u_max"];
        options.u_max = n.IsScalar() && n.Scalar() == "none" ? std::numeric_limits<double>::infinity()
                                                             : b.Number(n, keys["u_max"]);
      }
      if (nodes.count("noise_std")) {
        const YAML::Node& n = nodes["noise_std"];
        options.noise_std = n.IsSequence() ? b.Pair(n, keys["noise_std"])
                                           : State::Constant(b.Number(n, keys["noise_std"]));
      }
      if (nodes.count("seed")) {
        const YAML::Node& n = nodes["seed"];
        const long seed = b.Integer(n, keys["seed"]);
        if (seed < 0) b.Fail(n, keys["seed"], n.Scalar(), "a non-negative integer");
        options.seed = static_cast<std::uint64_t>(seed);
      }
    }

    // The options, checked; a violation names the key and line that set the field.
    ImplementationOptions Resolve(const Builder& b, const YAML::Node& fallback,
                                  const std::string& fallback_key) const {
      std::string error;
      if (!options.IsValid(&error)) {
        std::string field = FieldOf(error);
        if (field.rfind("noise_std", 0) == 0) field = "noise_std";
        const auto node = nodes.find(field);
        if (node != nodes.end()) b.Relocate(error, node->second, keys.at(field));
        b.Relocate(error, fallback, fallback_key);
      }
      return options;
    }
  };

  // `type: expression`: switching functions and modes {signs, control} as muparser text.
  std::shared_ptr<const ExpressionLawDefinition> ReadExpressionLaw(Fields& f, const std::string& key,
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
    if (!Present(modes) || !modes.IsSequence() || modes.size() == 0) {
      Fail(Present(modes) ? modes : name_node, key + ".modes", TextOf(modes), "a list of {signs, control}");
    }
    for (std::size_t m = 0; m < modes.size(); ++m) {
      const std::string mk = key + ".modes[" + std::to_string(m) + "]";
      Fields mode(*this, modes[m], mk);
      ExpressionLawDefinition::Mode entry;
      const YAML::Node signs = mode.Get("signs");
      if (Present(signs) && signs.IsSequence()) {
        for (std::size_t k = 0; k < signs.size(); ++k) {
          entry.signs.push_back(Text(signs[k], mk + ".signs[" + std::to_string(k) + "]"));
        }
      } else {
        entry.signs.push_back(Present(signs) ? Text(signs, mk + ".signs") : std::string());
      }
      if (!mode.Has("control")) Fail(modes[m], mk + ".control", "missing", "every mode has a control");
      entry.control = Text(mode.Get("control"), mk + ".control");
      mode.Done();
      law->modes.push_back(entry);
    }
    std::string error;
    if (!law->IsValid(&error)) {
      // "law 'NAME': FIELD = VALUE. Violated constraint: RULE." names the key under this law.
      const std::string prefix = "law '" + name + "': ";
      std::string field, value, why;
      if (error.rfind(prefix, 0) == 0 && SplitViolation(error, &field, &value, &why)) {
        Fail(modes, key + "." + field.substr(prefix.size()), value, why + " in law '" + name + "'");
      }
      Fail(modes, key + ".modes", "law '" + name + "'", error);
    }
    return law;
  }

  ControllerSpec MakeController(const YAML::Node& node, const std::string& key,
                                const GainSource& defaults,
                                const ImplementationSource& implementation) const {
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
        spec.expression = ReadExpressionLaw(f, key, spec.name, name_node);
      }
      f.Done();
    } else {
      Fail(node, key, TextOf(node), "a controller name or a map with 'name'");
    }
    const ControllerRegistry& registry = ControllerRegistry::BuiltIn();
    if (spec.expression) {
      if (registry.Contains(spec.name)) {
        Fail(name_node, key + ".name", "'" + spec.name + "'",
             "an expression law has a name of its own, not one of " + registry.NameList());
      }
    } else if (!registry.Contains(spec.name)) {
      Fail(name_node, key + ".name", "'" + spec.name + "'", "one of " + registry.NameList());
    }
    spec.gains = own.Resolve(*this);
    spec.implementation = own_implementation.Resolve(*this, node, key);
    if (spec.expression) {
      try {
        ExpressionLaw check(spec.expression, spec.gains);  // parses every expression now
      } catch (const std::invalid_argument& e) {
        Fail(node, key, "law '" + spec.name + "'", e.what());
      }
    }
    return spec;
  }

  std::map<std::string, double> constants_;
};

}  // namespace

Scenario BuildScenario(const YAML::Node& root, const std::string& source) {
  return Builder(source).Build(root);
}

}  // namespace hytrack
