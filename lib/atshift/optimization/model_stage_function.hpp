#pragma once
// ModelStageFunction<Model>: a powertrain model as an ocp::StageFunction, h = the model's values
// (PowertrainDynamics: [f; y], docs/model.md §11; ActuatedPowertrainDynamics: [f; dp/dt; y;
// channel outputs], §19). Table lookups extend their end cubics (TableBounds::Extend): the
// optimiser's iterates may step outside a table, and the table ranges are imposed as path
// constraints instead (docs/formats.md §3.4).
//
// Model provides nx(), nu(), nh(), createData() (a data type with values, jacobian, hessian and
// the model's tag), calc, calcDiff and calcHessian with a TableBounds argument, as both
// dynamics classes do. The model's buffers have exactly the OCP view's sizes, so they are lent
// for each call rather than copied (lent_buffer.hpp): no copy, no allocation.

#include <memory>
#include <utility>

#include "atshift/numerics/derivatives.hpp"
#include "atshift/ocp/stage_function.hpp"
#include "atshift/optimization/lent_buffer.hpp"

namespace atshift {

template <class Model>
class ModelStageFunction : public ocp::StageFunction {
 public:
  explicit ModelStageFunction(std::shared_ptr<const Model> model) : model_(std::move(model)) {}

  const Model& model() const { return *model_; }
  int nx() const override { return model_->nx(); }
  int nu() const override { return model_->nu(); }
  int nh() const override { return model_->nh(); }

  std::unique_ptr<ocp::StageData> createData() const override {
    auto data = std::make_unique<Data>();
    data->function = tag();
    data->model = model_->createData();
    data->values = Eigen::VectorXd::Zero(nh());
    data->jacobian = Eigen::MatrixXd::Zero(nh(), nx() + nu());
    data->hessian = Eigen::MatrixXd::Zero(nx() + nu(), nx() + nu());
    return data;
  }
  void calc(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    Data& d = own(data);
    LentBuffer<Eigen::VectorXd> values(d.values, d.model.values);
    model_->calc(d.model, x, u, TableBounds::Extend);
  }
  void calcDiff(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    Data& d = own(data);
    LentBuffer<Eigen::VectorXd> values(d.values, d.model.values);
    LentBuffer<Eigen::MatrixXd> jacobian(d.jacobian, d.model.jacobian);
    model_->calcDiff(d.model, x, u, TableBounds::Extend);
  }
  void calcHessian(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& weights) const override {
    Data& d = own(data);
    // The models' calcHessian leaves their values as they were; lent too, so that data.values
    // keeps its own.
    LentBuffer<Eigen::VectorXd> values(d.values, d.model.values);
    LentBuffer<Eigen::MatrixXd> hessian(d.hessian, d.model.hessian);
    model_->calcHessian(d.model, x, u, weights, TableBounds::Extend);
  }

 private:
  struct Data : ocp::StageData {
    decltype(std::declval<const Model&>().createData()) model;
  };
  /// Data of another StageFunction would be cast to the wrong type: checked first.
  Data& own(ocp::StageData& data) const {
    ATSHIFT_DEBUG_CHECK(data.function == tag(), "StageData made by another StageFunction");
    return static_cast<Data&>(data);
  }

  std::shared_ptr<const Model> model_;
};

}  // namespace atshift
