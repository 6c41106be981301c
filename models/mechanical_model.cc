#include "hytrack/models/mechanical_model.h"

namespace hytrack {

void MechanicalModel::CalcInputMatrix(const Eigen::VectorXd& /*q*/, Eigen::MatrixXd* B) const {
  *B = Eigen::MatrixXd::Identity(num_dofs(), num_inputs());
}

}  // namespace hytrack
