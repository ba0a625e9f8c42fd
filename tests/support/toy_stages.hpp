#pragma once
// The toy stage functions of the OCP tests, each defined once: small models with hand-coded
// derivatives and known answers, h = [f; y] (ocp/stage_function.hpp). Used by the transcription
// tests (tests/ocp: multiple shooting, the multi-phase layer, the step constraints, the final
// conditions, the Ipopt adapter) and by the finite-difference checker's own tests.
#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <utility>

#include "atshift/ocp/stage_function.hpp"

namespace atshift::testing {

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

// h = [F·x + G·u + e ; C·x + D·u]: linear dynamics with a constant drive e, linear outputs.
// Polynomial dynamics: RK4 integrates them exactly, so the closed forms of the multi-phase
// tests are tight.
class LinearStage : public StageFunction {
 public:
  LinearStage(Eigen::MatrixXd F, Eigen::MatrixXd G, Eigen::VectorXd e, Eigen::MatrixXd C, Eigen::MatrixXd D)
      : F_(std::move(F)), G_(std::move(G)), e_(std::move(e)), C_(std::move(C)), D_(std::move(D)) {}
  int nx() const override { return static_cast<int>(F_.rows()); }
  int nu() const override { return static_cast<int>(G_.cols()); }
  int nh() const override { return nx() + static_cast<int>(C_.rows()); }
  std::unique_ptr<StageData> createData() const override {
    std::unique_ptr<StageData> d = StageFunction::createData();
    d->jacobian.topLeftCorner(nx(), nx()) = F_;
    d->jacobian.topRightCorner(nx(), nu()) = G_;
    d->jacobian.bottomLeftCorner(C_.rows(), nx()) = C_;
    d->jacobian.bottomRightCorner(C_.rows(), nu()) = D_;
    return d;
  }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    d.values.head(nx()).noalias() = F_ * x;
    d.values.head(nx()).noalias() += G_ * u;
    d.values.head(nx()) += e_;
    d.values.tail(C_.rows()).noalias() = C_ * x;
    d.values.tail(C_.rows()).noalias() += D_ * u;
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);  // the constant Jacobian is set in createData
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>&) const override {
    d.hessian.setZero();
  }

 private:
  Eigen::MatrixXd F_, G_;
  Eigen::VectorXd e_;
  Eigen::MatrixXd C_, D_;
};

// Phase 0 of the multi-phase derivative tests: x = [p, v], u = [a];
// h = [v, a − c·v², a, v²·a, p·v]   (dynamics; a control output; a state-only output)
class Cart : public StageFunction {
 public:
  explicit Cart(double drag) : c_(drag) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  int nh() const override { return 5; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    const double p = x[0], v = x[1], a = u[0];
    d.values << v, a - c_ * v * v, a, v * v * a, p * v;
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double p = x[0], v = x[1], a = u[0];
    d.jacobian << 0, 1, 0,   //
        0, -2 * c_ * v, 1,   //
        0, 0, 1,             //
        0, 2 * v * a, v * v, //
        v, p, 0;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    const double v = x[1], a = u[0];
    d.hessian.setZero();
    d.hessian(1, 1) = -2 * c_ * w[1] + 2 * a * w[3];
    d.hessian(1, 2) = d.hessian(2, 1) = 2 * v * w[3];
    d.hessian(0, 1) = d.hessian(1, 0) = w[4];
  }

 private:
  double c_;
};

// Phase 1 of the multi-phase derivative tests: x = [p, v, e], u = [a, b];
// h = [v, a − 0.2·v·e + b, a² + b·v, a·b·v, v·e, b]   (a·b·v needs u; v·e is state-only)
class ThreeState : public StageFunction {
 public:
  int nx() const override { return 3; }
  int nu() const override { return 2; }
  int nh() const override { return 6; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    const double v = x[1], e = x[2], a = u[0], b = u[1];
    d.values << v, a - 0.2 * v * e + b, a * a + b * v, a * b * v, v * e, b;
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double v = x[1], e = x[2], a = u[0], b = u[1];
    d.jacobian << 0, 1, 0, 0, 0,                //
        0, -0.2 * e, -0.2 * v, 1, 1,            //
        0, b, 0, 2 * a, v,                      //
        0, a * b, 0, b * v, a * v,              //
        0, e, v, 0, 0,                          //
        0, 0, 0, 0, 1;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    const double v = x[1], a = u[0], b = u[1];
    Eigen::MatrixXd& H = d.hessian;
    H.setZero();
    H(1, 2) = -0.2 * w[1] + w[4];  // v·e
    H(3, 3) = 2 * w[2];            // a²
    H(1, 4) = w[2] + a * w[3];     // b·v, a·b·v
    H(1, 3) = b * w[3];
    H(3, 4) = v * w[3];
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < i; ++j) H(i, j) = H(j, i);
  }
};

// Phase 2 of the multi-phase derivative tests: x = [s], u = [c]; h = [−s³ + c·s, c, s²]
class Cubic : public StageFunction {
 public:
  int nx() const override { return 1; }
  int nu() const override { return 1; }
  int nh() const override { return 3; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    const double s = x[0], c = u[0];
    d.values << -s * s * s + c * s, c, s * s;
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double s = x[0], c = u[0];
    d.jacobian << -3 * s * s + c, s,  //
        0, 1,                         //
        2 * s, 0;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    const double s = x[0];
    d.hessian << -6 * s * w[0] + 2 * w[2], w[0],  //
        w[0], 0;
  }
};

// nx = 3, nu = 2, z = [x0, x1, x2, u0, u1], h = [f; y]:
//   f0 = x0·x1 + u0·x2           y0 = x0²·x1 + sin(x2)       (no u)
//   f1 = sin(x0)·u1 + x2²        y1 = x0·u0                  (depends on u)
//   f2 = x1·u0² − cos(x2)        y2 = exp(0.3·x1)·x2         (no u)
class NonlinearStage : public StageFunction {
 public:
  int nx() const override { return 3; }
  int nu() const override { return 2; }
  int nh() const override { return 6; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    d.values << x[0] * x[1] + u[0] * x[2], std::sin(x[0]) * u[1] + x[2] * x[2], x[1] * u[0] * u[0] - std::cos(x[2]),
        x[0] * x[0] * x[1] + std::sin(x[2]), x[0] * u[0], std::exp(0.3 * x[1]) * x[2];
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    const double e = std::exp(0.3 * x[1]);
    d.jacobian << x[1], x[0], u[0], x[2], 0.0,                          //
        std::cos(x[0]) * u[1], 0.0, 2.0 * x[2], 0.0, std::sin(x[0]),     //
        0.0, u[0] * u[0], std::sin(x[2]), 2.0 * x[1] * u[0], 0.0,        //
        2.0 * x[0] * x[1], x[0] * x[0], std::cos(x[2]), 0.0, 0.0,        //
        u[0], 0.0, 0.0, x[0], 0.0,                                       //
        0.0, 0.3 * e * x[2], e, 0.0, 0.0;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    const double e = std::exp(0.3 * x[1]);
    Eigen::MatrixXd& H = d.hessian;
    H.setZero();
    const auto add = [&H](int i, int j, double v) {
      H(i, j) += v;
      if (i != j) H(j, i) += v;
    };
    add(0, 1, w[0]);  // f0
    add(2, 3, w[0]);
    add(0, 0, -w[1] * std::sin(x[0]) * u[1]);  // f1
    add(0, 4, w[1] * std::cos(x[0]));
    add(2, 2, 2.0 * w[1]);
    add(1, 3, 2.0 * w[2] * u[0]);  // f2
    add(3, 3, 2.0 * w[2] * x[1]);
    add(2, 2, w[2] * std::cos(x[2]));
    add(0, 0, 2.0 * w[3] * x[1]);  // y0
    add(0, 1, 2.0 * w[3] * x[0]);
    add(2, 2, -w[3] * std::sin(x[2]));
    add(0, 3, w[4]);  // y1
    add(1, 1, 0.09 * w[5] * e * x[2]);  // y2
    add(1, 2, 0.3 * w[5] * e);
  }
};

// x = [p, v], u = [a]; h = [v, a − w²·p, p, p − 10, p·v]: an undamped oscillator driven by a.
class Oscillator : public StageFunction {
 public:
  explicit Oscillator(double omega) : w2_(omega * omega) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  int nh() const override { return 5; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    d.values << x[1], u[0] - w2_ * x[0], x[0], x[0] - 10.0, x[0] * x[1];
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    d.jacobian << 0, 1, 0,  //
        -w2_, 0, 1,         //
        1, 0, 0,            //
        1, 0, 0,            //
        x[1], x[0], 0;
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    d.hessian.setZero();
    d.hessian(0, 1) = d.hessian(1, 0) = w[4];
  }

 private:
  double w2_;
};

}  // namespace atshift::testing
