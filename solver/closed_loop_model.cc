#include "hytrack/solver/closed_loop_model.h"

#include "hytrack/models/validation.h"

namespace hytrack {

std::string DescribeState(double t, const Eigen::VectorXd& reference, const Eigen::VectorXd& plant) {
  // Round-trip numbers: a message reads back as the values that caused it.
  auto pair = [](const Eigen::VectorXd& x) {
    std::string s = "(";
    for (Eigen::Index i = 0; i < x.size(); ++i) s += (i ? ", " : "") + FormatShortest(x(i));
    return s + ")";
  };
  std::string text = "t = " + FormatShortest(t);
  if (reference.size() > 0) text += ", r = " + pair(reference);
  return text + ", x = " + pair(plant);
}

}  // namespace hytrack
