#include "hytrack/scenario/mechanical_scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "hytrack/controllers/mechanical_reference_spreading_law.h"
#include "hytrack/controllers/mechanical_switching_law.h"
#include "hytrack/controllers/mechanical_theorem_two.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/models/expression_mechanical_model.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/models/urdf_arm.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/spreading_reader.h"
#include "hytrack/scenario/yaml_reader.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Reads one scenario, failing with "SOURCE:LINE: key = value. Violated constraint: rule."
class Reader : public YamlReader {
 public:
  explicit Reader(std::string source) : YamlReader(std::move(source)) {}
  using YamlReader::Number;

  // A library message "Owner::field = value. Violated constraint: rule." as one about `key`.
  [[noreturn]] void Relocate(const YAML::Node& node, const std::string& key, const std::string& message) const {
    YamlReader::Relocate(message, node, key);
  }

  VectorXd Vector(const YAML::Node& node, const std::string& key, int n) const {
    if (!node.IsSequence() || (n >= 0 && static_cast<int>(node.size()) != n)) {
      Fail(node, key, TextOf(node),
           n >= 0 ? "a list of " + std::to_string(n) + " numbers (n = " + std::to_string(n) + ")" +
                        (node.IsSequence() ? " (it has " + std::to_string(node.size()) + ")" : "")
                  : "a list of numbers");
    }
    VectorXd v(static_cast<Eigen::Index>(node.size()));
    for (std::size_t i = 0; i < node.size(); ++i) v(static_cast<Eigen::Index>(i)) = Number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  MatrixXd Matrix(const YAML::Node& node, const std::string& key, int n) const {
    if (!node.IsSequence() || (n >= 0 && static_cast<int>(node.size()) != n) || node.size() == 0) {
      Fail(node, key, TextOf(node), n >= 0 ? "an " + std::to_string(n) + " x " + std::to_string(n) + " matrix (a list of rows)" : "a square matrix (a list of rows)");
    }
    const int rows = static_cast<int>(node.size());
    MatrixXd m(rows, rows);
    for (int i = 0; i < rows; ++i) m.row(i) = Vector(node[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]", rows).transpose();
    return m;
  }

  // A gain: a number k (k I) or an n × n matrix.
  MatrixXd Gain(const YAML::Node& node, const std::string& key, int n, double fallback) const {
    if (!node.IsDefined() || node.IsNull()) return fallback * MatrixXd::Identity(n, n);
    if (node.IsScalar()) return Number(node, key) * MatrixXd::Identity(n, n);
    return Matrix(node, key, n);
  }

  // implementation: {sample_period, delay, u_max, noise_std, seed}. u_max: a number for every
  // input, a list of one per input, or none; noise_std: σ for all of (q, v), [σ_q, σ_v], or 2n.
  MechanicalImplementation Implementation(const YAML::Node& node, int n, int inputs) const {
    MechanicalImplementation m;
    if (!node.IsDefined() || node.IsNull()) return m;
    Keys(node, "implementation", {"sample_period", "delay", "u_max", "noise_std", "seed"});
    m.sample_period = Number(node, "sample_period", "implementation", 0.0);
    m.delay = Number(node, "delay", "implementation", 0.0);
    const YAML::Node u = node["u_max"];
    if (u.IsDefined() && !u.IsNull() && !(u.IsScalar() && u.Scalar() == "none")) {
      m.u_max = u.IsSequence() ? Vector(u, "implementation.u_max", inputs)
                               : VectorXd::Constant(inputs, Number(u, "implementation.u_max"));
    }
    const YAML::Node sigma = node["noise_std"];
    if (sigma.IsDefined() && !sigma.IsNull()) {
      if (sigma.IsScalar()) {
        m.noise_std = VectorXd::Constant(2 * n, Number(sigma, "implementation.noise_std"));
      } else if (sigma.IsSequence() && sigma.size() == 2 && n != 1) {
        const VectorXd qv = Vector(sigma, "implementation.noise_std", 2);
        m.noise_std.resize(2 * n);
        m.noise_std << VectorXd::Constant(n, qv(0)), VectorXd::Constant(n, qv(1));
      } else {
        m.noise_std = Vector(sigma, "implementation.noise_std", 2 * n);
      }
    }
    const double seed = Number(node, "seed", "implementation", 0.0);
    if (seed < 0 || seed != std::floor(seed) || seed > 9.007199254740992e15) {
      Fail(node["seed"], "implementation.seed", TextOf(node["seed"]), "an integer >= 0");
    }
    m.seed = static_cast<std::uint64_t>(seed);
    std::string error;
    if (!m.IsValid(n, inputs, &error)) {
      std::string field, value, why;
      SplitViolation(error, &field, &value, &why);
      field = field.substr(field.rfind(':') + 1);  // "MechanicalImplementation::delay"
      Fail(node[field], "implementation." + field, value, why);
    }
    return m;
  }


  std::shared_ptr<const MechanicalModel> Model(const YAML::Node& m, std::string* type) const {
    if (!m.IsMap()) Fail(m, "model", TextOf(m), "a map with a type: linear, planar_arm or urdf");
    if (!m["type"]) Fail(m, "model.type", "missing", "one of linear, planar_arm, urdf, expression, python");
    *type = Text(m["type"], "model.type");
    try {
      if (*type == "linear") {
        Keys(m, "model", {"type", "M", "C", "K", "force", "w", "c", "restitution"});
        LinearMechanicalParameters p;
        if (!m["M"]) Fail(m, "model.M", "missing", "the mass matrix (n x n)");
        p.M = Matrix(m["M"], "model.M", -1);
        const int n = static_cast<int>(p.M.rows());
        if (m["C"]) p.C = Matrix(m["C"], "model.C", n);
        if (m["K"]) p.K = Matrix(m["K"], "model.K", n);
        if (m["force"]) p.force = Vector(m["force"], "model.force", n);
        if (!m["w"]) Fail(m, "model.w", "missing", "the constraint normal (g_N = w^T q - c)");
        p.w = Vector(m["w"], "model.w", n);
        p.c = Number(m, "c", "model", 0.0);
        p.restitution = Number(m, "restitution", "model", 0.5);
        return std::make_shared<LinearMechanicalModel>(p);
      }
      if (*type == "planar_arm") {
        Keys(m, "model", {"type", "l1", "l2", "m1", "m2", "lc1", "lc2", "I1", "I2", "gravity", "restitution"});
        PlanarArmParameters p;
        p.l1 = Number(m, "l1", "model", p.l1);
        p.l2 = Number(m, "l2", "model", p.l2);
        p.m1 = Number(m, "m1", "model", p.m1);
        p.m2 = Number(m, "m2", "model", p.m2);
        p.lc1 = Number(m, "lc1", "model", p.lc1);
        p.lc2 = Number(m, "lc2", "model", p.lc2);
        p.I1 = Number(m, "I1", "model", p.I1);
        p.I2 = Number(m, "I2", "model", p.I2);
        p.gravity = Number(m, "gravity", "model", p.gravity);
        p.restitution = Number(m, "restitution", "model", p.restitution);
        return std::make_shared<PlanarArm>(p);
      }
      if (*type == "expression") {
        Keys(m, "model", {"type", "n", "M", "h", "g_N", "W", "constants", "restitution"});
        ExpressionModelDefinition d;
        d.n = static_cast<int>(Number(m, "n", "model", 1.0));
        if (d.n < 1 || d.n > 64 || d.n != Number(m, "n", "model", 1.0)) Fail(m["n"], "model.n", TextOf(m["n"]), "an integer in [1, 64]");
        auto texts = [&](const YAML::Node& list, const std::string& key, std::size_t count) {
          std::vector<std::string> out;
          if (!list.IsSequence() || list.size() != count) {
            Fail(list, key, TextOf(list), "a list of " + std::to_string(count) + " expressions");
          }
          for (std::size_t i = 0; i < list.size(); ++i) {
            if (list[i].IsSequence()) {  // a row of M
              for (std::size_t k = 0; k < list[i].size(); ++k) out.push_back(Text(list[i][k], key + "[" + std::to_string(i) + "][" + std::to_string(k) + "]"));
            } else {
              out.push_back(Text(list[i], key + "[" + std::to_string(i) + "]"));
            }
          }
          return out;
        };
        const std::size_t n = static_cast<std::size_t>(d.n);
        d.mass = texts(m["M"], "model.M", n);
        if (d.mass.size() != n * n) Fail(m["M"], "model.M", TextOf(m["M"]), "n rows of n expressions");
        d.bias = texts(m["h"], "model.h", n);
        if (!m["g_N"]) Fail(m, "model.g_N", "missing", "the gap g_N(q1, ..., qn) >= 0");
        d.gap = Text(m["g_N"], "model.g_N");
        if (m["W"]) d.gap_jacobian = texts(m["W"], "model.W", n);
        if (m["constants"]) {
          if (!m["constants"].IsMap()) Fail(m["constants"], "model.constants", TextOf(m["constants"]), "a map name: number");
          for (const auto& kv : m["constants"]) d.constants[kv.first.Scalar()] = Number(kv.second, "model.constants." + kv.first.Scalar());
        }
        d.restitution = Number(m, "restitution", "model", d.restitution);
        return std::make_shared<ExpressionMechanicalModel>(d);
      }
      if (*type == "urdf") {
        Keys(m, "model", {"type", "file", "base_link", "tip_link", "constraint_link", "axis", "offset", "gravity", "restitution"});
        UrdfArmOptions o;
        if (!m["file"]) Fail(m, "model.file", "missing", "the URDF file");
        o.path = Text(m["file"], "model.file");
        if (std::filesystem::path(o.path).is_relative() && source().find('/') != std::string::npos) {
          o.path = (std::filesystem::path(source()).parent_path() / o.path).string();
        }
        if (m["base_link"]) o.base_link = Text(m["base_link"], "model.base_link");
        if (!m["tip_link"]) Fail(m, "model.tip_link", "missing", "the chain's last link");
        o.tip_link = Text(m["tip_link"], "model.tip_link");
        if (m["constraint_link"]) o.constraint_link = Text(m["constraint_link"], "model.constraint_link");
        if (m["axis"]) {
          const std::string a = Text(m["axis"], "model.axis");
          if (a != "x" && a != "y" && a != "z") Fail(m["axis"], "model.axis", "'" + a + "'", "x, y or z");
          o.axis = a == "x" ? 0 : a == "y" ? 1 : 2;
        }
        o.offset = Number(m, "offset", "model", 0.0);
        if (m["gravity"]) o.gravity = Vector(m["gravity"], "model.gravity", 3);
        o.restitution = Number(m, "restitution", "model", o.restitution);
        return std::make_shared<UrdfArm>(o);
      }
    } catch (const ScenarioFileError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      Fail(m, "model", "type " + *type, e.what());
    }
    Fail(m["type"], "model.type", "'" + *type + "'", "one of linear, planar_arm, urdf, expression, python (from Python)");
  }

};

// The index of the entry of `list` whose law is `name`, or -1.
long EntryNamed(const YAML::Node& list, const std::string& name) {
  for (std::size_t j = 0; j < list.size(); ++j) {
    if (YamlReader::EntryName(list[j]) == name) return static_cast<long>(j);
  }
  return -1;
}

// Sets a dotted key ("gains.kp", "x0.q.0", "controllers.hybrid-pd.window") of the document to a
// number or a word; the key "controllers" replaces the whole list (YAML text).
void Apply(YAML::Node root, const ScenarioOverride& o, const std::string& source) {
  std::vector<std::string> parts;
  std::stringstream ss(o.key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  const std::string value = o.text.empty() ? FormatShortest(o.value) : o.text;
  if (o.key == "controllers") {  // the whole list, as YAML text: [pd, {name: hybrid-pd, window: 0.1}]
    root["controllers"] = YamlReader(source).ControllerList(value);
    return;
  }
  YAML::Node node = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const bool last = i + 1 == parts.size();
    if (node.IsSequence()) {
      char* end = nullptr;
      long k = std::strtol(parts[i].c_str(), &end, 10);
      // A controller entry may also be addressed by its law's name: controllers.hybrid-pd.window.
      const bool by_name = i == 1 && parts[0] == "controllers" && (*end != '\0' || parts[i].empty());
      if (by_name) k = EntryNamed(node, parts[i]);
      const bool entry = i == 1 && parts[0] == "controllers" && !last;
      if (entry && k >= 0 && k < static_cast<long>(node.size()) && node[static_cast<std::size_t>(k)].IsScalar()) {
        YAML::Node map(YAML::NodeType::Map);  // `hybrid-pd` becomes {name: hybrid-pd} to take an option
        map["name"] = node[static_cast<std::size_t>(k)].Scalar();
        node[static_cast<std::size_t>(k)] = map;
      }
      if ((!by_name && *end != '\0') || k < 0 || k >= static_cast<long>(node.size())) {
        std::string names;
        if (parts[0] == "controllers" && i == 1) {
          for (std::size_t j = 0; j < node.size(); ++j) names += (j ? ", " : "") + YamlReader::EntryName(node[j]);
        }
        throw ScenarioFileError(source + ": --set " + o.key + " = " + value + ". Violated constraint: '" + parts[i] +
                                    "' is an index of the list (0 to " + std::to_string(node.size()) + " - 1)" +
                                    (names.empty() ? std::string() : " or the name of a law in it (" + names + ")") + ".",
                                o.key, 0);
      }
      if (last) {
        node[static_cast<std::size_t>(k)] = value;
        return;
      }
      YAML::Node next = node[static_cast<std::size_t>(k)];
      node.reset(next);
      continue;
    }
    if (last) {
      node[parts[i]] = value;
      return;
    }
    if (!node[parts[i]]) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = node[parts[i]];
    node.reset(next);
  }
}

}  // namespace

TrackingEvaluation EvaluateImpacts(const MechanicalResult& run, double t0, double t_end, double horizon_tolerance) {
  TrackingEvaluationOptions options;
  options.keep_series = false;
  options.horizon_tolerance = horizon_tolerance;
  TrackingEvaluator evaluator(1.0, Eigen::Matrix2d::Identity(), options, t0, t_end);
  for (const MechanicalEvent& e : run.events) {
    if (e.kind != EventKind::kImpact) continue;
    HybridEvent impact;
    impact.t = e.t;
    impact.kind = EventKind::kImpact;
    impact.copy = e.copy;
    evaluator.OnEvent(impact);
  }
  SimulationResult result;
  result.status = run.status;
  result.end_time = run.end_time;
  result.requested_end = t_end;
  return evaluator.Finish(result);
}

MechanicalDistance DistanceOf(const MechanicalScenario& scenario) {
  const MechanicalProblem& p = scenario.problem;
  return MechanicalDistance(p.model, scenario.generated->options().q_impact, p.model->restitution());
}

bool IsMechanicalScenario(const std::string& text) {
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["model"].IsDefined();
  } catch (const YAML::Exception&) {
    return false;
  }
}

MechanicalScenario LoadMechanicalScenario(const std::string& text, const std::string& source,
                                          const std::vector<ScenarioOverride>& overrides,
                                          std::shared_ptr<const MechanicalModel> given) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ScenarioFileError(source + ":" + std::to_string(line) + ": not valid YAML: " + e.msg, "", line);
  }
  for (const ScenarioOverride& o : overrides) Apply(root, o, source);
  const Reader r(source);
  r.Keys(root, "", {"name", "description", "model", "reference", "x0", "gains", "t0", "t_end", "solver", "contact_stabilization",
                    "implementation", "controllers"});
  MechanicalScenario s;
  s.source = source;
  if (root["name"]) s.name = r.Text(root["name"], "name");
  MechanicalProblem& p = s.problem;
  const YAML::Node model = root["model"];
  const bool python = model.IsMap() && model["type"] && model["type"].IsScalar() && model["type"].Scalar() == "python";
  if (python) {
    r.Keys(model, "model", {"type"});
    if (!given) r.Fail(model["type"], "model.type", "'python'", "a model given from Python: hytrack.run(text=..., model={n, M, h, g_N, ...})");
    p.model = std::move(given);
    s.model_type = "python";
  } else {
    if (given) r.Fail(model["type"], "model.type", YamlReader::TextOf(model["type"]), "python when hytrack.run(model=...) gives the model");
    p.model = r.Model(model, &s.model_type);
  }
  const int n = p.model->num_dofs();
  p.t0 = r.Number(root, "t0", "", 0.0);
  p.t_end = r.Number(root, "t_end", "", 10.0);
  if (!(p.t_end > p.t0)) r.Fail(root["t_end"], "t_end", FormatShortest(p.t_end), "t_end > t0");
  // The reference: generated from an impact configuration, a pre-impact velocity and a period.
  const YAML::Node ref = root["reference"];
  if (!ref.IsMap()) r.Fail(ref, "reference", YamlReader::TextOf(ref), "a map {q_impact, v_pre, period, source}");
  r.Keys(ref, "reference", {"q_impact", "v_pre", "period", "source"});
  PeriodicReferenceOptions ro;
  if (!ref["q_impact"]) r.Fail(ref, "reference.q_impact", "missing", "the impact configuration q* (on the constraint)");
  if (!ref["v_pre"]) r.Fail(ref, "reference.v_pre", "missing", "the pre-impact velocity v- (W v- < 0)");
  ro.q_impact = r.Vector(ref["q_impact"], "reference.q_impact", n);
  ro.v_pre = r.Vector(ref["v_pre"], "reference.v_pre", n);
  ro.period = r.Number(ref, "period", "reference", 1.0);
  ro.t0 = p.t0;
  try {
    s.generated = std::make_shared<PeriodicImpactingReference>(p.model, ro);
    p.reference = s.generated;
  } catch (const std::invalid_argument& e) {
    r.Fail(ref, "reference", "q_impact " + YamlReader::TextOf(ref["q_impact"]) + ", v_pre " + YamlReader::TextOf(ref["v_pre"]), e.what());
  }
  if (ref["source"]) {
    const std::string src = r.Text(ref["source"], "reference.source");
    if (src != "analytic" && src != "integrated") r.Fail(ref["source"], "reference.source", "'" + src + "'", "analytic or integrated");
    p.reference_source = src == "analytic" ? ReferenceSource::kClosedForm : ReferenceSource::kIntegrated;
  }
  // The plant's initial state: by default the reference's, just after its impact at t0.
  const YAML::Node x0 = root["x0"];
  r.Keys(x0, "x0", {"q", "v"});
  VectorXd rq, rv;
  p.reference->Evaluate(p.t0, &rq, &rv);
  p.q0 = x0["q"] ? r.Vector(x0["q"], "x0.q", n) : rq;
  p.v0 = x0["v"] ? r.Vector(x0["v"], "x0.v", n) : rv;
  const YAML::Node gains = root["gains"];
  r.Keys(gains, "gains", {"kp", "kd"});
  s.kp = r.Gain(gains["kp"], "gains.kp", n, 100.0);
  s.kd = r.Gain(gains["kd"], "gains.kd", n, 20.0);
  // The laws (issue 22): every one shares the gains; (12) and the mirror law track through the
  // impact map linearised at the reference's impact configuration q*.
  s.available_laws.push_back({"pd", std::make_shared<ComputedTorquePd>(s.kp, s.kd)});
  std::string switching_error;
  try {
    const ImpactLinearization impact = ImpactLinearization::At(*p.model, ro.q_impact);
    const Eigen::MatrixXd P = SynthesizeMechanicalP(s.kp, s.kd, impact.m_star);
    for (const char* name : {"dissipative", "ideal"}) {
      const double eps = std::string(name) == "ideal" ? 1.0 : p.model->restitution();
      s.available_laws.push_back({name, std::make_shared<MechanicalSwitchingLaw>(s.kp, s.kd, P, eps, impact, name)});
    }
  } catch (const std::invalid_argument& e) {
    switching_error = e.what();
  }
  std::vector<std::string> names = {"pd"};
  // Reference spreading and the hybrid PD (issue 23) with their presets, or with the options a
  // controller entry `{name: hybrid-pd, detection_delay: 0.01, …}` gives.
  std::map<std::string, ReferenceSpreadingOptions> spreading;
  for (const char* name : {"reference-spreading", "hybrid-pd"}) spreading[name] = ReferenceSpreadingPreset(name);
  const char* known = "pd, dissipative, ideal, reference-spreading or hybrid-pd for an n-DOF scenario";
  if (const YAML::Node c = root["controllers"]) {
    if (!c.IsSequence() || c.size() == 0) r.Fail(c, "controllers", YamlReader::TextOf(c), "a list of pd, dissipative, ideal, reference-spreading, hybrid-pd");
    names.clear();
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string key = "controllers." + std::to_string(i);
      const YAML::Node entry = c[i];
      const YAML::Node name_node = entry.IsMap() ? entry["name"] : entry;
      if (entry.IsMap() && !name_node) r.Fail(entry, key + ".name", "missing", "every controller has a name");
      const std::string name = r.Text(name_node, key + (entry.IsMap() ? ".name" : ""));
      if (name != "pd" && name != "dissipative" && name != "ideal" && !IsReferenceSpreadingName(name)) {
        r.Fail(name_node, key, "'" + name + "'", known);
      }
      if (entry.IsMap()) {
        std::set<std::string> allowed = {"name"};
        if (IsReferenceSpreadingName(name)) {
          allowed.insert(SpreadingKeys().begin(), SpreadingKeys().end());
          allowed.erase("extension");  // n DOF: always the generator's flights
        }
        r.Keys(entry, key, allowed);
        if (IsReferenceSpreadingName(name)) spreading[name] = ReadSpreadingOptions(r, entry, key, name);
      }
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        r.Fail(name_node, key, "'" + name + "'", "each law once");
      }
      if ((name == "dissipative" || name == "ideal") && !switching_error.empty()) {
        r.Fail(gains, "gains", "kp " + YamlReader::TextOf(gains["kp"]) + ", kd " + YamlReader::TextOf(gains["kd"]),
               "gains for which law '" + name + "' has a Lyapunov matrix: " + switching_error);
      }
      names.push_back(name);
    }
  }
  for (const auto& [name, options] : spreading) {
    s.available_laws.push_back({name, std::make_shared<MechanicalReferenceSpreadingLaw>(s.kp, s.kd, s.generated, options, name)});
  }
  s.SelectLaws(names);
  p.contact_stabilization = r.Number(root, "contact_stabilization", "", 10.0);
  p.implementation = r.Implementation(root["implementation"], n, p.model->num_inputs());
  const YAML::Node solver = root["solver"];
  r.Keys(solver, "solver", {"method", "rtol", "atol", "output_dt", "max_step", "zeno_height", "max_steps", "max_events",
                            "switching", "sliding_stabilization", "chattering_switches", "chattering_window"});
  s.solver.output_dt = 0.01;
  if (solver.IsMap()) {
    if (solver["method"]) {
      try {
        s.solver.method = ParseIntegrationMethod(r.Text(solver["method"], "solver.method"));
      } catch (const std::invalid_argument& e) {
        r.Fail(solver["method"], "solver.method", YamlReader::TextOf(solver["method"]), "adams, bdf or affine");
      }
    }
    s.solver.rtol = r.Number(solver, "rtol", "solver", s.solver.rtol);
    s.solver.atol = r.Number(solver, "atol", "solver", s.solver.atol);
    s.solver.output_dt = r.Number(solver, "output_dt", "solver", s.solver.output_dt);
    s.solver.max_step = r.Number(solver, "max_step", "solver", s.solver.max_step);
    s.solver.zeno_height = r.Number(solver, "zeno_height", "solver", s.solver.zeno_height);
    s.solver.max_steps = static_cast<long>(r.Number(solver, "max_steps", "solver", static_cast<double>(s.solver.max_steps)));
    s.solver.max_events = static_cast<long>(r.Number(solver, "max_events", "solver", static_cast<double>(s.solver.max_events)));
    // Switched laws: sliding motions (filippov, or stop to end the run where one begins).
    if (solver["switching"]) {
      const std::string rule = r.Text(solver["switching"], "solver.switching");
      if (rule != "filippov" && rule != "stop") r.Fail(solver["switching"], "solver.switching", "'" + rule + "'", "filippov or stop for an n-DOF scenario");
      s.solver.switching = ParseSwitchingRule(rule);
    }
    s.solver.sliding_stabilization = r.Number(solver, "sliding_stabilization", "solver", s.solver.sliding_stabilization);
    s.solver.chattering_switches = static_cast<int>(r.Number(solver, "chattering_switches", "solver", s.solver.chattering_switches));
    s.solver.chattering_window = r.Number(solver, "chattering_window", "solver", s.solver.chattering_window);
  }
  std::string error;
  if (!s.solver.IsValid(&error)) r.Relocate(solver, "solver", error);
  if (s.solver.method == IntegrationMethod::kAffine && !p.model->IsAffine()) {
    r.Fail(solver["method"], "solver.method", "'affine'", "adams or bdf for a model that is not affine (" + s.model_type + "; affine applies to linear)");
  }
  if (!p.IsValid(&error)) r.Relocate(x0, "x0.q", error);
  return s;
}

void MechanicalScenario::SelectLaws(const std::vector<std::string>& names) {
  std::vector<Law> selected;
  for (const std::string& name : names) {
    const auto it = std::find_if(available_laws.begin(), available_laws.end(), [&](const Law& l) { return l.name == name; });
    if (it == available_laws.end()) {
      std::string known;
      for (const Law& l : available_laws) known += (known.empty() ? "" : ", ") + l.name;
      throw std::invalid_argument("controllers = '" + name + "'. Violated constraint: one of " + known + " for this n-DOF scenario.");
    }
    selected.push_back(*it);
  }
  if (selected.empty()) throw std::invalid_argument("controllers: none. Violated constraint: at least one law.");
  laws = std::move(selected);
  problem.law = laws.front().law;
}

}  // namespace hytrack
