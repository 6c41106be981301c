#include "hytrack/models/mechanical_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "hytrack/models/validation.h"

namespace hytrack {

double MechanicalModel::NextBreakpoint(double /*t*/) const { return std::numeric_limits<double>::infinity(); }

void MechanicalModel::CalcInputMatrix(const ConstVectorRef& /*q*/, Eigen::MatrixXd* B) const {
  *B = Eigen::MatrixXd::Identity(num_dofs(), num_inputs());
}

Eigen::RowVectorXd NumericGapJacobian(const MechanicalModel& model, const Eigen::VectorXd& q) {
  Eigen::RowVectorXd W(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double s = 1e-6 * std::max(1.0, std::fabs(q(i)));
    Eigen::VectorXd plus = q, minus = q;
    plus(i) += s;
    minus(i) -= s;
    W(i) = (model.CalcGap(plus) - model.CalcGap(minus)) / (2.0 * s);
  }
  return W;
}

double NumericGapBias(const MechanicalModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const double s = 1e-6 / std::max(1.0, v.cwiseAbs().maxCoeff());
  Eigen::RowVectorXd plus, minus;
  model.CalcGapJacobian(q + s * v, &plus);
  model.CalcGapJacobian(q - s * v, &minus);
  return (plus - minus).dot(v) / (2.0 * s);
}

bool GapJacobianIsTheDerivative(const MechanicalModel& model, int* component, std::string* error) {
  const int n = model.num_dofs();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> state(-2.0, 2.0);
  for (int trial = 0; trial < 9; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    if (trial > 0) for (int i = 0; i < n; ++i) q(i) = state(rng);
    Eigen::RowVectorXd given;
    model.CalcGapJacobian(q, &given);
    const Eigen::RowVectorXd numeric = NumericGapJacobian(model, q);
    for (int i = 0; i < n; ++i) {
      if (!(std::fabs(given(i) - numeric(i)) <= 1e-5 * (1.0 + std::fabs(numeric(i))))) {
        *component = i;
        *error = "the derivative of g_N with respect to q" + std::to_string(i + 1) + " (at q = " +
                 FormatVector(q) + " it is " + FormatShortest(given(i)) + ", the central difference of g_N " +
                 FormatShortest(numeric(i)) + ")";
        return false;
      }
    }
  }
  return true;
}

}  // namespace hytrack
