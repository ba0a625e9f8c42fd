#include "atshift/optimization/quasi_steady_end.hpp"

#include <stdexcept>

namespace atshift {

struct QuasiSteadyEnd::Data : ocp::StageData {
  PowertrainDynamicsData gear;
  Eigen::VectorXd x_gear, u_gear, f, weights;
  Eigen::MatrixXd df;        // total df_h/dx_h (the fuel's dependence on w_e included)
  Eigen::MatrixXd rows;      // the three quasi-steady rows' gradients in x_h
  Eigen::MatrixXd a, ha, hx, hp;  // A = [I; u_f'(w_e)·e_we'], H_z·A, the Hessian in x_h, H·P
  Derivatives1D fuel;
};

QuasiSteadyEnd::QuasiSteadyEnd(std::shared_ptr<const PowertrainDynamics> target, Eigen::MatrixXd slips,
                               Eigen::MatrixXd to_gear, double demand, EndFuel branch, double reference_wheel_speed,
                               EngineEnd engine)
    : target_(std::move(target)), slips_(std::move(slips)), to_gear_(std::move(to_gear)), demand_(demand),
      branch_(branch), w_ref_(reference_wheel_speed), engine_(engine) {
  if (!target_ || target_->state().d != 1 || target_->nu() != 1)
    throw std::invalid_argument("QuasiSteadyEnd: the target must be a gear (one degree of freedom, fuel the only control)");
  if (to_gear_.rows() != target_->nx() || slips_.cols() != to_gear_.cols())
    throw std::invalid_argument("QuasiSteadyEnd: the slip rows and the map to the gear's state must act on one state");
  if (!(w_ref_ > 0.0)) throw std::invalid_argument("QuasiSteadyEnd: the reference wheel speed must be positive");
}

Derivatives1D QuasiSteadyEnd::fuel(double w_e) const {
  if (branch_ == EndFuel::Demand) return {demand_, 0.0, 0.0};
  return target_->powertrain().engine.fullLoadFuel(w_e, TableBounds::Extend);
}

std::unique_ptr<ocp::StageData> QuasiSteadyEnd::createData() const {
  auto data = std::make_unique<Data>();
  data->function = tag();
  const int n = nx(), ng = target_->nx();
  data->values = Eigen::VectorXd::Zero(nh());
  data->jacobian = Eigen::MatrixXd::Zero(nh(), n);
  data->hessian = Eigen::MatrixXd::Zero(n, n);
  data->gear = target_->createData();
  data->x_gear = Eigen::VectorXd::Zero(ng);
  data->u_gear = Eigen::VectorXd::Zero(1);
  data->f = Eigen::VectorXd::Zero(ng);
  data->weights = Eigen::VectorXd::Zero(target_->nx() + target_->ny());
  data->df = Eigen::MatrixXd::Zero(ng, ng);
  data->rows = Eigen::MatrixXd::Zero(3, ng);
  data->a = Eigen::MatrixXd::Zero(ng + 1, ng);
  data->a.topRows(ng).setIdentity();
  data->ha = Eigen::MatrixXd::Zero(ng + 1, ng);
  data->hx = Eigen::MatrixXd::Zero(ng, ng);
  data->hp = Eigen::MatrixXd::Zero(ng, n);
  return data;
}

void QuasiSteadyEnd::evaluateGear(Data& d, const Eigen::Ref<const Eigen::VectorXd>& x, bool jacobian) const {
  ATSHIFT_DEBUG_CHECK(d.function == tag(), "StageData made by another StageFunction");
  const int ng = target_->nx(), ns = static_cast<int>(slips_.rows());
  const StateLayout& s = target_->state();
  d.x_gear.noalias() = to_gear_ * x;
  d.fuel = fuel(d.x_gear[StateLayout::engineSpeed()]);
  d.u_gear[0] = d.fuel.value;
  if (jacobian) target_->calcDiff(d.gear, d.x_gear, d.u_gear, TableBounds::Extend);
  else target_->calc(d.gear, d.x_gear, d.u_gear, TableBounds::Extend);
  d.f = d.gear.values.head(ng);
  const int e = StateLayout::engineSpeed(), t = s.turbineSpeed(), w = s.wheelSpeed();
  const double we = d.x_gear[e], wt = d.x_gear[t], ww = d.x_gear[w];
  d.values.head(ns).noalias() = slips_ * x;
  d.values[ns] = d.f[s.torsion()];
  const bool engine_row = engine_ == EngineEnd::AtPoint;
  if (engine_row) d.values[ns + 1] = (d.f[e] * ww - d.f[w] * we) / w_ref_;
  d.values[nh() - 1] = (d.f[t] * ww - d.f[w] * wt) / w_ref_;
  if (!jacobian) return;
  d.df = d.gear.jacobian.topLeftCorner(ng, ng);
  d.df.col(e) += d.fuel.first * d.gear.jacobian.col(ng).head(ng);
  d.rows.row(0) = d.df.row(s.torsion());
  d.rows.row(1) = (ww * d.df.row(e) - we * d.df.row(w)) / w_ref_;
  d.rows(1, w) += d.f[e] / w_ref_;
  d.rows(1, e) -= d.f[w] / w_ref_;
  d.rows.row(2) = (ww * d.df.row(t) - wt * d.df.row(w)) / w_ref_;
  d.rows(2, w) += d.f[t] / w_ref_;
  d.rows(2, t) -= d.f[w] / w_ref_;
  d.jacobian.topRows(ns) = slips_;
  d.jacobian.row(ns).noalias() = d.rows.row(0) * to_gear_;
  if (engine_row) d.jacobian.row(ns + 1).noalias() = d.rows.row(1) * to_gear_;
  d.jacobian.row(nh() - 1).noalias() = d.rows.row(2) * to_gear_;
}

void QuasiSteadyEnd::calc(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>&) const {
  evaluateGear(static_cast<Data&>(data), x, false);
}

void QuasiSteadyEnd::calcDiff(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>&) const {
  evaluateGear(static_cast<Data&>(data), x, true);
}

void QuasiSteadyEnd::calcHessian(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>&,
                                 const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  // The slips are linear. Of the three quasi-steady rows, with multipliers (l_f, l_e, l_t)
  // (l_e = 0 when the engine row is left out):
  // the weighted sum of the gear's f_i has weights mu (mu_flex = l_f, mu_e = l_e·w_w/w_ref,
  // mu_t = l_t·w_w/w_ref, mu_w = −(l_e·w_e + l_t·w_t)/w_ref), taken through u_f = u_f(w_e):
  // A'·H_z·A + (mu'·df/du_f)·u_f''·e_e·e_e'; the products add the symmetric outer terms
  // (l_e/w_ref)·(∇f_e·e_w' − ∇f_w·e_e' + transposes) and the same for l_t with w_t.
  Data& d = static_cast<Data&>(data);
  evaluateGear(d, x, true);
  const int ng = target_->nx(), ns = static_cast<int>(slips_.rows());
  const StateLayout& s = target_->state();
  const int e = StateLayout::engineSpeed(), t = s.turbineSpeed(), w = s.wheelSpeed();
  const double lf = weights[ns], lt = weights[nh() - 1] / w_ref_;
  const double le = engine_ == EngineEnd::AtPoint ? weights[ns + 1] / w_ref_ : 0.0;
  const double we = d.x_gear[e], wt = d.x_gear[t], ww = d.x_gear[w];
  d.weights.setZero();
  d.weights[s.torsion()] = lf;
  d.weights[e] = le * ww;
  d.weights[t] = lt * ww;
  d.weights[w] = -(le * we + lt * wt);
  const double fuel_weight = d.weights.head(ng).dot(d.gear.jacobian.col(ng).head(ng));
  target_->calcHessian(d.gear, d.x_gear, d.u_gear, d.weights, TableBounds::Extend);
  d.a.row(ng).setZero();
  d.a(ng, e) = d.fuel.first;
  d.ha.noalias() = d.gear.hessian * d.a;
  d.hx.noalias() = d.a.transpose() * d.ha;
  d.hx(e, e) += fuel_weight * d.fuel.second;
  for (int j = 0; j < ng; ++j) {
    const double cross_e = le * d.df(e, j), cross_t = lt * d.df(t, j), cross_w = d.df(w, j);
    d.hx(j, w) += cross_e + cross_t;
    d.hx(w, j) += cross_e + cross_t;
    d.hx(j, e) -= le * cross_w;
    d.hx(e, j) -= le * cross_w;
    d.hx(j, t) -= lt * cross_w;
    d.hx(t, j) -= lt * cross_w;
  }
  d.hp.noalias() = d.hx * to_gear_;
  d.hessian.noalias() = to_gear_.transpose() * d.hp;
}

}  // namespace atshift
