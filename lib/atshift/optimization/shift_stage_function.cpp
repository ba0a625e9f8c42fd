#include "atshift/optimization/shift_stage_function.hpp"

namespace atshift {
namespace {
struct Data : ocp::StageData {
  PowertrainDynamicsData model;
};
}  // namespace

std::unique_ptr<ocp::StageData> ShiftStageFunction::createData() const {
  auto data = std::make_unique<Data>();
  data->function = tag();
  data->model = model_->createData();
  data->values = Eigen::VectorXd::Zero(nh());
  data->jacobian = Eigen::MatrixXd::Zero(nh(), nx() + nu());
  data->hessian = Eigen::MatrixXd::Zero(nx() + nu(), nx() + nu());
  return data;
}

// The model's data holds exactly h, dh/dz and the Hessian, of the same sizes as the OCP's view.
// Rather than copying them after each call (a measurable share of the NLP callbacks), the
// buffers are lent to the model and taken back: swapping Eigen matrices of equal size swaps
// pointers, so nothing is copied or allocated.
namespace {
struct Lend {
  Lend(Eigen::VectorXd& a, Eigen::VectorXd& b) : a_(a), b_(b) { a_.swap(b_); }
  ~Lend() { a_.swap(b_); }
  Eigen::VectorXd &a_, &b_;
};
struct LendMatrix {
  LendMatrix(Eigen::MatrixXd& a, Eigen::MatrixXd& b) : a_(a), b_(b) { a_.swap(b_); }
  ~LendMatrix() { a_.swap(b_); }
  Eigen::MatrixXd &a_, &b_;
};
}  // namespace

// Data of another StageFunction would be cast to the wrong type: checked first.
#define ATSHIFT_CHECK_OWN_DATA(data) ATSHIFT_DEBUG_CHECK((data).function == tag(), "StageData made by another StageFunction")

void ShiftStageFunction::calc(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& u) const {
  ATSHIFT_CHECK_OWN_DATA(data);
  Data& d = static_cast<Data&>(data);
  Lend values(d.values, d.model.values);
  model_->calc(d.model, x, u, TableBounds::Extend);
}

void ShiftStageFunction::calcDiff(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& u) const {
  ATSHIFT_CHECK_OWN_DATA(data);
  Data& d = static_cast<Data&>(data);
  Lend values(d.values, d.model.values);
  LendMatrix jacobian(d.jacobian, d.model.jacobian);
  model_->calcDiff(d.model, x, u, TableBounds::Extend);
}

void ShiftStageFunction::calcHessian(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& u,
                                     const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  ATSHIFT_CHECK_OWN_DATA(data);
  Data& d = static_cast<Data&>(data);
  Lend values(d.values, d.model.values);
  LendMatrix hessian(d.hessian, d.model.hessian);
  model_->calcHessian(d.model, x, u, weights, TableBounds::Extend);
}

}  // namespace atshift
