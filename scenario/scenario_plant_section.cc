// ScenarioBuilder, the `plant:` form: the 1-DOF plant (1) with its force, the bouncing ball of
// Section V, the 1-DOF reference (its feedforward, closed form, source and start) and x0.

#include <memory>
#include <string>

#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/one_dof_reference.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/paper_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/validation.h"
#include "hytrack/scenario/force_reader.h"
#include "hytrack/scenario/scenario_builder.h"

namespace hytrack {
namespace {

// [position, velocity].
State Pair(const YamlReader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 2) {
    r.Fail(node, key, YamlReader::TextOf(node),
           node.IsSequence() ? "a list of 2 numbers [position, velocity] (it has " + std::to_string(node.size()) + ")"
                             : "a list of 2 numbers [position, velocity]");
  }
  return State(r.Number(node[0], key + "[0]"), r.Number(node[1], key + "[1]"));
}

Eigen::VectorXd One(double value) { return Eigen::VectorXd::Constant(1, value); }

}  // namespace

void ScenarioBuilder::ReadPlantSection(Fields& top, Scenario* s) {
  const PaperExample paper;
  s->model_type = "plant";
  const YAML::Node plant_node = top.Get("plant");
  Fields plant(*this, plant_node, "plant");
  const double restitution = plant.Number("restitution", paper.ball.restitution);
  std::string error;
  // The plant's own rule, checked now because the bouncing ball's ε defaults to it.
  if (!CheckInHalfOpen("OneDofPlant", "restitution", restitution, 0.0, 1.0, &error)) {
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
    force = ReadForce(*this, plant.Get("force"), "plant.force", /*feedforward=*/false, ball, constants());
  } else {
    force = std::make_shared<StandardForce>(StandardForce::Gravity(ball.gravity));
  }
  plant.Done();
  s->model = std::make_shared<OneDofPlant>(force, restitution);
  s->bouncing_ball = ball;
  s->q_impact = Eigen::VectorXd::Zero(1);
  s->t0 = top.Number("t0", 0.0);

  // reference: `none` for the plant alone.
  reference_node_.reset(top.Get("reference"));
  if (Present(reference_node_) && reference_node_.IsScalar() && reference_node_.Scalar() == "none") {
    s->reference = nullptr;
  } else {
    Fields ref(*this, reference_node_, "reference");
    std::shared_ptr<const Force> feedforward;
    std::string feedforward_type = "bouncing_ball";
    if (ref.Has("feedforward")) {
      const YAML::Node ff = ref.Get("feedforward");
      const YAML::Node type = ff.IsMap() ? ff["type"] : YAML::Node(YAML::NodeType::Undefined);
      feedforward_type = type.IsDefined() && type.IsScalar() ? type.Scalar() : "expression";
      feedforward = ReadForce(*this, ff, "reference.feedforward", /*feedforward=*/true, ball, constants());
    } else {
      feedforward = std::make_shared<PaperFeedforward>(ball);
    }
    const std::string closed_form = ref.Text("closed_form", feedforward_type == "bouncing_ball" ? "bouncing_ball" : "none");
    std::shared_ptr<const ReferenceTrajectory> trajectory;
    if (closed_form == "bouncing_ball") {
      trajectory = std::make_shared<PaperReference>(ball);
    } else if (closed_form != "none") {
      Fail(ref.Get("closed_form"), "reference.closed_form", "'" + closed_form + "'", "one of none, bouncing_ball");
    }
    // A hand-written u_ff with closed_form: bouncing_ball is allowed: `hytrack check` compares
    // the integrated reference with (15).
    const std::string source = ref.Text("source", "integrated");
    try {
      s->reference_source = ParseReferenceSource(source);
    } catch (const std::invalid_argument&) {
      Fail(ref.Get("source"), "reference.source", "'" + source + "'", "one of integrated, analytic");
    }
    if (s->reference_source == ReferenceSource::kClosedForm && !trajectory) {
      Fail(ref.Get("source"), "reference.source", "'analytic'",
           "a closed form is given (reference.closed_form: bouncing_ball)");
    }
    s->reference = std::make_shared<OneDofReference>(trajectory, feedforward, force);
    r0_node_.reset(ref.Get("r0"));
    if (Present(r0_node_)) {
      const State r0 = Pair(*this, r0_node_, "reference.r0");
      if (!(r0(0) >= 0.0)) {
        Fail(r0_node_, "reference.r0", TextOf(r0_node_), "r0[0] >= 0 (the reference starts on or above the constraint r1 = 0)");
      }
      s->r_q0 = One(r0(0));
      s->r_v0 = One(r0(1));
    } else if (trajectory) {
      const State r0 = trajectory->Evaluate(s->t0, trajectory->IntervalAt(s->t0));
      s->r_q0 = One(r0(0));
      s->r_v0 = One(r0(1));
    } else {
      Fail(reference_node_, "reference.r0", "missing", "given when there is no closed-form reference");
    }
    ref.Done();
  }

  x0_node_.reset(top.Get("x0"));
  const State x0 = Present(x0_node_) ? Pair(*this, x0_node_, "x0") : paper.x0;
  if (!(x0(0) >= 0.0)) Fail(x0_node_, "x0", TextOf(x0_node_), "x0[0] >= 0 (the plant starts on or above the constraint x1 = 0)");
  s->q0 = One(x0(0));
  s->v0 = One(x0(1));
  s->t_end = top.Number("t_end", paper.t_end);
}

}  // namespace hytrack
