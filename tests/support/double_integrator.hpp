#pragma once
// The generic OCP layer's toy problem with known answers: the double integrator with drag, a
// nonlinear end condition, and a straight-line guess (tests/ocp: multiple shooting, the
// minimum-violation problem).
#include <cmath>
#include <memory>

#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/ocp_problem.hpp"
#include "atshift/ocp/stage_function.hpp"

namespace atshift::testing {

using ocp::GridTrajectory;
using ocp::kInfinity;
using ocp::OcpProblem;
using ocp::StageData;
using ocp::StageFunction;

// x = [p, v], u = [a]; h = [v, a − c·v², a, v²·a]  (dynamics, then two outputs)
class DoubleIntegrator : public StageFunction {
 public:
  explicit DoubleIntegrator(double drag = 0.0) : c_(drag) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  int nh() const override { return 4; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    const double v = x[1], a = u[0];
    d.values << v, a - c_ * v * v, a, v * v * a;
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double v = x[1], a = u[0];
    d.jacobian << 0, 1, 0,  //
        0, -2 * c_ * v, 1,  //
        0, 0, 1,            //
        0, 2 * v * a, v * v;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    calc(d, x, u);
    const double v = x[1], a = u[0];
    d.hessian.setZero();
    d.hessian(1, 1) = -2 * c_ * w[1] + 2 * a * w[3];
    d.hessian(1, 2) = d.hessian(2, 1) = 2 * v * w[3];
  }

 private:
  double c_;
};

// A condition on the end state alone, e(x) = [p + v², p·v³ + sin v] (no control).
class EndConditions : public StageFunction {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 0; }
  int nh() const override { return 2; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&) const override {
    const double p = x[0], v = x[1];
    d.values << p + v * v, p * v * v * v + std::sin(v);
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double p = x[0], v = x[1];
    d.jacobian << 1, 2 * v,  //
        v * v * v, 3 * p * v * v + std::cos(v);
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    const double p = x[0], v = x[1];
    d.hessian << 0, 3 * v * v * w[1],  //
        3 * v * v * w[1], 2 * w[0] + (6 * p * v - std::sin(v)) * w[1];
  }
};

inline OcpProblem doubleIntegratorProblem(double drag, double distance, double u_max) {
  OcpProblem p;
  p.stage = std::make_shared<DoubleIntegrator>(drag);
  p.x_lower = Eigen::Vector2d(-kInfinity, -kInfinity);
  p.x_upper = Eigen::Vector2d(kInfinity, kInfinity);
  p.u_lower = Eigen::VectorXd::Constant(1, -u_max);
  p.u_upper = Eigen::VectorXd::Constant(1, u_max);
  p.x_initial = Eigen::Vector2d(0.0, 0.0);
  p.x_final = Eigen::Vector2d(distance, 0.0);
  return p;
}

inline GridTrajectory straightGuess(int N, double distance, double t_f) {
  GridTrajectory g;
  g.X = Eigen::MatrixXd::Zero(2, N + 1);
  for (int k = 0; k <= N; ++k) g.X(0, k) = distance * k / N;
  g.X.row(1).setConstant(distance / t_f);
  g.U = Eigen::MatrixXd::Zero(1, N);
  g.t_final = t_f;
  return g;
}

}  // namespace atshift::testing
