#include "atshift/ocp/stage_function.hpp"

namespace atshift::ocp {

std::unique_ptr<StageData> StageFunction::createData() const {
  auto data = std::make_unique<StageData>();
  const int nz = nx() + nu();
  data->values = Eigen::VectorXd::Zero(nh());
  data->jacobian = Eigen::MatrixXd::Zero(nh(), nz);
  data->hessian = Eigen::MatrixXd::Zero(nz, nz);
  data->function = tag_;
  return data;
}

}  // namespace atshift::ocp
