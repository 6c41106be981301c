#include "hytrack/scenario/force_reader.h"

#include "hytrack/models/expression_force.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

// An expression force: muparser text of t, x1, x2, piece, tau and the constants; a feedforward
// may not depend on the state.
std::shared_ptr<const Force> ReadExpression(const YamlReader& r, const YAML::Node& text_node, const std::string& key,
                                            bool feedforward, const BreakpointSchedule& schedule,
                                            const std::map<std::string, double>& constants) {
  const std::string text = r.Text(text_node, key);
  std::shared_ptr<const ExpressionForce> e;
  try {
    e = std::make_shared<ExpressionForce>(text, constants, schedule);
  } catch (const std::invalid_argument& error) {
    std::string why = error.what();
    const std::string prefix = "expression '" + text + "' is invalid: ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    r.Fail(text_node, key, "'" + text + "'", "a valid expression in t, x1, x2, piece, tau and the constants (" + why + ")");
  }
  if (feedforward && e->DependsOnState()) {
    r.Fail(text_node, key, "'" + text + "'", "a feedforward u_ff(t) depends on t, piece, tau only (not x1, x2)");
  }
  return e;
}

}  // namespace

std::shared_ptr<const Force> ReadForce(const YamlReader& r, const YAML::Node& node, const std::string& key,
                                       bool feedforward, const BouncingBallParameters& ball,
                                       const std::map<std::string, double>& constants) {
  if (node.IsScalar()) {
    double value = 0.0;
    if (YAML::convert<double>::decode(node, value)) {
      StandardForceParameters p;
      p.constant = r.Number(node, key);
      return std::make_shared<StandardForce>(p);
    }
    return ReadExpression(r, node, key, feedforward, {}, constants);
  }
  YamlReader::Fields f(r, node, key);
  const std::string type = f.Text("type", f.Has("expression") ? "expression" : "");
  std::shared_ptr<const Force> force;
  if (type == "standard") {
    StandardForceParameters p;
    p.constant = f.Number("constant", p.constant);
    p.stiffness = f.Number("stiffness", p.stiffness);
    p.rest_position = f.Number("rest_position", p.rest_position);
    p.damping = f.Number("damping", p.damping);
    p.amplitude = f.Number("amplitude", p.amplitude);
    p.frequency = f.Number("frequency", p.frequency);
    p.phase = f.Number("phase", p.phase);
    std::string error;
    if (!p.IsValid(&error)) {
      const std::string field = YamlReader::FieldOf(error);
      r.Relocate(error, f.Get(field), f.Key(field));
    }
    if (feedforward && (p.stiffness != 0.0 || p.damping != 0.0)) {
      const char* field = p.stiffness != 0.0 ? "stiffness" : "damping";
      r.Fail(f.Get(field), f.Key(field), FormatShortest(p.stiffness != 0.0 ? p.stiffness : p.damping),
           "0 for a feedforward u_ff(t), which cannot depend on the state");
    }
    force = std::make_shared<StandardForce>(p);
  } else if (type == "expression") {
    if (!f.Has("expression")) r.Fail(node, f.Key("expression"), "missing", "given for type expression");
    BreakpointSchedule schedule;
    const YAML::Node times = f.Get("breakpoints");
    if (YamlReader::Present(times)) {
      if (!times.IsSequence()) r.Fail(times, f.Key("breakpoints"), YamlReader::TextOf(times), "a list of times");
      for (std::size_t i = 0; i < times.size(); ++i) {
        schedule.times.push_back(r.Number(times[i], f.Key("breakpoints") + "[" + std::to_string(i) + "]"));
      }
    }
    schedule.period = f.Number("period", 0.0);
    std::string error;
    if (!schedule.IsValid(&error)) {
      const std::string field = YamlReader::FieldOf(error);
      r.Relocate(error, f.Get(field == "period" ? "period" : "breakpoints"),
               f.Key(field == "period" ? "period" : "breakpoints"));
    }
    force = ReadExpression(r, f.Get("expression"), f.Key("expression"), feedforward, schedule, constants);
  } else if (type == "bouncing_ball") {
    if (!feedforward) r.Fail(f.Get("type"), f.Key("type"), "'bouncing_ball'", "a feedforward type (use standard for the plant)");
    force = std::make_shared<PaperFeedforward>(ball);
  } else if (type == "zero") {
    force = std::make_shared<StandardForce>(StandardForceParameters{});
  } else {
    r.Fail(f.Get("type"), f.Key("type"), "'" + type + "'",
         feedforward ? "one of standard, expression, bouncing_ball, zero"
                     : "one of standard, expression, zero");
  }
  f.Done();
  return force;
}

}  // namespace hytrack
