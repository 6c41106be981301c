#include "hytrack/models/paper_example.h"

#include "hytrack/models/standard_force.h"

namespace hytrack {

std::shared_ptr<const OneDofPlant> PaperExample::MakePlant() const {
  auto gravity = std::make_shared<StandardForce>(StandardForce::Gravity(ball.gravity));
  return std::make_shared<OneDofPlant>(gravity, ball.restitution);
}

std::shared_ptr<const OneDofReference> PaperExample::MakeTrackedReference() const {
  return std::make_shared<OneDofReference>(MakeReference(), MakeFeedforward(), MakePlant()->force_ptr());
}

std::shared_ptr<const PaperFeedforward> PaperExample::MakeFeedforward() const {
  return std::make_shared<PaperFeedforward>(ball);
}

std::shared_ptr<const PaperReference> PaperExample::MakeReference() const {
  return std::make_shared<PaperReference>(ball);
}

ControllerGains PaperExample::MatchedGains() const {
  ControllerGains g = gains;
  g.restitution = ball.restitution;
  return g;
}

}  // namespace hytrack
