#pragma once
// The shift's dynamics seen by the OCP layer: PowertrainDynamics as an ocp::StageFunction,
// h = [f; y] with the layouts of StateLayout and OutputLayout. Table lookups extend their end
// cubics (TableBounds::Extend): the optimiser's iterates may step outside a table, and the
// table ranges are imposed as path constraints instead (docs/formats.md §3.4).

#include <memory>

#include "atshift/ocp/stage_function.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

class ShiftStageFunction : public ocp::StageFunction {
 public:
  explicit ShiftStageFunction(std::shared_ptr<const PowertrainDynamics> model) : model_(std::move(model)) {}

  const PowertrainDynamics& model() const { return *model_; }
  int nx() const override { return model_->nx(); }
  int nu() const override { return model_->nu(); }
  int nh() const override { return model_->nx() + model_->ny(); }
  std::unique_ptr<ocp::StageData> createData() const override;
  void calc(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calcDiff(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calcHessian(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& weights) const override;

 private:
  std::shared_ptr<const PowertrainDynamics> model_;
};

}  // namespace atshift
