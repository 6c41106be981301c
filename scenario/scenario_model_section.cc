// ScenarioBuilder, the `model:` form: a model of any n (linear, planar_arm, urdf, expression,
// or python: given by the caller), the generated periodic reference (optional) and x0 = {q, v}.

#include <filesystem>
#include <memory>
#include <string>

#include "hytrack/models/expression_mechanical_model.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/models/urdf_arm.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/scenario_builder.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// "Struct::field = value. Violated constraint: rule." of a model's parameters, as the message of
// the key model.<field> at that key's line.
[[noreturn]] void FailModelField(const YamlReader& r, const YAML::Node& m, const std::string& error) {
  const std::string field = YamlReader::FieldOf(error);
  const YAML::Node node = field.empty() ? YAML::Node(YAML::NodeType::Undefined) : m[field];
  r.Relocate(error, YamlReader::Present(node) ? node : m, field.empty() ? "model" : "model." + field);
}

std::shared_ptr<const MechanicalModel> ReadLinear(const YamlReader& r, const YAML::Node& m) {
  r.Keys(m, "model", {"type", "M", "C", "K", "force", "w", "c", "restitution"});
  LinearMechanicalParameters p;
  if (!m["M"]) r.Fail(m, "model.M", "missing", "the mass matrix (n x n)");
  p.M = r.Matrix(m["M"], "model.M", -1);
  const int n = static_cast<int>(p.M.rows());
  if (m["C"]) p.C = r.Matrix(m["C"], "model.C", n);
  if (m["K"]) p.K = r.Matrix(m["K"], "model.K", n);
  if (m["force"]) p.force = r.Vector(m["force"], "model.force", n);
  if (!m["w"]) r.Fail(m, "model.w", "missing", "the constraint normal (g_N = w^T q - c)");
  p.w = r.Vector(m["w"], "model.w", n);
  p.c = r.Number(m, "c", "model", 0.0);
  p.restitution = r.Number(m, "restitution", "model", 0.5);
  std::string error;
  if (!p.IsValid(&error)) FailModelField(r, m, error);
  return std::make_shared<LinearMechanicalModel>(p);
}

std::shared_ptr<const MechanicalModel> ReadPlanarArm(const YamlReader& r, const YAML::Node& m) {
  r.Keys(m, "model", {"type", "l1", "l2", "m1", "m2", "lc1", "lc2", "I1", "I2", "gravity", "restitution"});
  PlanarArmParameters p;
  p.l1 = r.Number(m, "l1", "model", p.l1);
  p.l2 = r.Number(m, "l2", "model", p.l2);
  p.m1 = r.Number(m, "m1", "model", p.m1);
  p.m2 = r.Number(m, "m2", "model", p.m2);
  p.lc1 = r.Number(m, "lc1", "model", p.lc1);
  p.lc2 = r.Number(m, "lc2", "model", p.lc2);
  p.I1 = r.Number(m, "I1", "model", p.I1);
  p.I2 = r.Number(m, "I2", "model", p.I2);
  p.gravity = r.Number(m, "gravity", "model", p.gravity);
  p.restitution = r.Number(m, "restitution", "model", p.restitution);
  std::string error;
  if (!p.IsValid(&error)) FailModelField(r, m, error);
  return std::make_shared<PlanarArm>(p);
}

std::shared_ptr<const MechanicalModel> ReadExpressionModel(const YamlReader& r, const YAML::Node& m,
                                                           const std::map<std::string, double>& scenario_constants) {
  r.Keys(m, "model", {"type", "n", "M", "h", "g_N", "W", "constants", "restitution"});
  ExpressionModelDefinition d;
  const double n_value = r.Number(m, "n", "model", 1.0);
  if (n_value < 1 || n_value > 64 || n_value != static_cast<int>(n_value)) {
    r.Fail(m["n"], "model.n", YamlReader::TextOf(m["n"]), "an integer in [1, 64]");
  }
  d.n = static_cast<int>(n_value);
  auto texts = [&](const YAML::Node& list, const std::string& key, std::size_t count) {
    std::vector<std::string> out;
    if (!list.IsSequence() || list.size() != count) {
      r.Fail(list, key, YamlReader::TextOf(list), "a list of " + std::to_string(count) + " expressions");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (list[i].IsSequence()) {  // a row of M
        for (std::size_t k = 0; k < list[i].size(); ++k) {
          out.push_back(r.Text(list[i][k], key + "[" + std::to_string(i) + "][" + std::to_string(k) + "]"));
        }
      } else {
        out.push_back(r.Text(list[i], key + "[" + std::to_string(i) + "]"));
      }
    }
    return out;
  };
  const std::size_t n = static_cast<std::size_t>(d.n);
  d.mass = texts(m["M"], "model.M", n);
  if (d.mass.size() != n * n) r.Fail(m["M"], "model.M", YamlReader::TextOf(m["M"]), "n rows of n expressions");
  d.bias = texts(m["h"], "model.h", n);
  if (!m["g_N"]) r.Fail(m, "model.g_N", "missing", "the gap g_N(q1, ..., qn) >= 0");
  d.gap = r.Text(m["g_N"], "model.g_N");
  if (m["W"]) d.gap_jacobian = texts(m["W"], "model.W", n);
  d.constants = scenario_constants;
  if (m["constants"]) {
    if (!m["constants"].IsMap()) {
      r.Fail(m["constants"], "model.constants", YamlReader::TextOf(m["constants"]), "a map name: number");
    }
    for (const auto& kv : m["constants"]) d.constants[kv.first.Scalar()] = r.Number(kv.second, "model.constants." + kv.first.Scalar());
  }
  d.restitution = r.Number(m, "restitution", "model", d.restitution);
  try {
    return std::make_shared<ExpressionMechanicalModel>(d);
  } catch (const std::invalid_argument& e) {
    FailModelField(r, m, e.what());
  }
}

std::shared_ptr<const MechanicalModel> ReadUrdf(const YamlReader& r, const YAML::Node& m) {
  r.Keys(m, "model", {"type", "file", "base_link", "tip_link", "constraint_link", "axis", "offset", "gravity", "restitution"});
  UrdfArmOptions o;
  if (!m["file"]) r.Fail(m, "model.file", "missing", "the URDF file");
  o.path = r.Text(m["file"], "model.file");
  if (std::filesystem::path(o.path).is_relative() && r.source().find('/') != std::string::npos) {
    o.path = (std::filesystem::path(r.source()).parent_path() / o.path).string();
  }
  if (m["base_link"]) o.base_link = r.Text(m["base_link"], "model.base_link");
  if (!m["tip_link"]) r.Fail(m, "model.tip_link", "missing", "the chain's last link");
  o.tip_link = r.Text(m["tip_link"], "model.tip_link");
  if (m["constraint_link"]) o.constraint_link = r.Text(m["constraint_link"], "model.constraint_link");
  if (m["axis"]) {
    const std::string a = r.Text(m["axis"], "model.axis");
    if (a != "x" && a != "y" && a != "z") r.Fail(m["axis"], "model.axis", "'" + a + "'", "x, y or z");
    o.axis = a == "x" ? 0 : a == "y" ? 1 : 2;
  }
  o.offset = r.Number(m, "offset", "model", 0.0);
  if (m["gravity"]) o.gravity = r.Vector(m["gravity"], "model.gravity", 3);
  o.restitution = r.Number(m, "restitution", "model", o.restitution);
  std::string error;
  if (!o.IsValid(&error)) FailModelField(r, m, error);
  try {
    return std::make_shared<UrdfArm>(o);
  } catch (const std::invalid_argument& e) {
    // The file, a link or the chain: the key that names it.
    const std::string what = e.what();
    const char* key = what.find("tip_link") != std::string::npos          ? "tip_link"
                      : what.find("base_link") != std::string::npos       ? "base_link"
                      : what.find("constraint_link") != std::string::npos ? "constraint_link"
                                                                          : "file";
    r.Fail(m[key], std::string("model.") + key, YamlReader::TextOf(m[key]), what);
  }
}

}  // namespace

void ScenarioBuilder::ReadModelSection(Fields& top, Scenario* s) {
  const YAML::Node m = top.Get("model");
  if (!m.IsMap()) Fail(m, "model", TextOf(m), "a map with a type: linear, planar_arm, urdf, expression or python");
  if (!m["type"]) Fail(m, "model.type", "missing", "one of linear, planar_arm, urdf, expression, python");
  const std::string type = Text(m["type"], "model.type");
  s->model_type = type;
  if (type == "python") {
    Keys(m, "model", {"type"});
    if (!given_) Fail(m["type"], "model.type", "'python'", "a model given from Python: hytrack.run(text=..., model={n, M, h, g_N, ...})");
    s->model = given_;
  } else {
    if (given_) Fail(m["type"], "model.type", TextOf(m["type"]), "python when hytrack.run(model=...) gives the model");
    if (type == "linear") {
      s->model = ReadLinear(*this, m);
    } else if (type == "planar_arm") {
      s->model = ReadPlanarArm(*this, m);
    } else if (type == "expression") {
      s->model = ReadExpressionModel(*this, m, constants());
    } else if (type == "urdf") {
      s->model = ReadUrdf(*this, m);
    } else {
      Fail(m["type"], "model.type", "'" + type + "'", "one of linear, planar_arm, urdf, expression, python (from Python)");
    }
  }
  const int n = s->model->num_dofs();
  s->t0 = top.Number("t0", 0.0);
  s->t_end = top.Number("t_end", 10.0);

  // The reference, optional: generated from an impact configuration, a pre-impact velocity and
  // a period.
  reference_node_.reset(top.Get("reference"));
  const YAML::Node ref = reference_node_;
  s->q_impact = VectorXd::Zero(n);
  s->reference_source = ReferenceSource::kClosedForm;
  const bool none = !Present(ref) || (ref.IsScalar() && ref.Scalar() == "none");
  if (!none) {
    if (!ref.IsMap()) Fail(ref, "reference", TextOf(ref), "a map {q_impact, v_pre, period, source}, or none");
    Keys(ref, "reference", {"q_impact", "v_pre", "period", "source"});
    PeriodicReferenceOptions ro;
    if (!ref["q_impact"]) Fail(ref, "reference.q_impact", "missing", "the impact configuration q* (on the constraint)");
    if (!ref["v_pre"]) Fail(ref, "reference.v_pre", "missing", "the pre-impact velocity v- (W v- < 0)");
    ro.q_impact = Vector(ref["q_impact"], "reference.q_impact", n);
    ro.v_pre = Vector(ref["v_pre"], "reference.v_pre", n);
    ro.period = Number(ref, "period", "reference", 1.0);
    ro.t0 = s->t0;
    try {
      s->generated = std::make_shared<PeriodicImpactingReference>(s->model, ro);
    } catch (const std::invalid_argument& e) {
      const std::string field = FieldOf(e.what());
      const YAML::Node node = field.empty() ? YAML::Node(YAML::NodeType::Undefined) : ref[field];
      Relocate(e.what(), Present(node) ? node : ref, field.empty() ? "reference" : "reference." + field);
    }
    s->reference = s->generated;
    s->q_impact = ro.q_impact;
    if (ref["source"]) {
      const std::string src = Text(ref["source"], "reference.source");
      if (src != "analytic" && src != "integrated") Fail(ref["source"], "reference.source", "'" + src + "'", "analytic or integrated");
      s->reference_source = src == "analytic" ? ReferenceSource::kClosedForm : ReferenceSource::kIntegrated;
    }
  }
  // The plant's initial state: by default the reference's, just after its impact at t0; without
  // a reference q is required and v is 0 by default.
  x0_node_.reset(top.Get("x0"));
  x0_key_ = "x0.q";
  Keys(x0_node_, "x0", {"q", "v"});
  VectorXd rq = VectorXd::Zero(n), rv = VectorXd::Zero(n);
  if (s->reference) s->reference->Evaluate(s->t0, &rq, &rv);
  const YAML::Node xq = Present(x0_node_) ? x0_node_["q"] : YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node xv = Present(x0_node_) ? x0_node_["v"] : YAML::Node(YAML::NodeType::Undefined);
  if (!s->reference && !Present(xq)) Fail(x0_node_, "x0.q", "missing", "the plant's initial q (the scenario has no reference to start on)");
  s->q0 = Present(xq) ? Vector(xq, "x0.q", n) : rq;
  s->v0 = Present(xv) ? Vector(xv, "x0.v", n) : rv;
  s->contact_stabilization = top.Number("contact_stabilization", 10.0);
}

}  // namespace hytrack
