// State-only path constraints between the nodes: multiple shooting imposes them at every inner
// RK4 step point as well (multiple_shooting.hpp), so that a slip direction or a speed ratio
// cannot be broken where the nodes do not look. Checked against a closed form (an oscillator
// whose constrained maximum falls between the nodes), against the RK4 step points computed
// independently, and by finite differences of the rows' Jacobian and Hessian.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/toy_stages.hpp"

namespace atshift::ocp {
namespace {

using testing::Oscillator;

constexpr double kOmega = 2.0;

// One interval of M RK4 steps over T = 1.5π/ω from rest, with a constant drive a, pushing p
// towards 10 (∫(p − 10)²) under p <= 1. The exact response p = (a/ω²)(1 − cos ωt) peaks at
// ωt = π, inside the interval; at its end it is a/ω² only.
OcpProblem oscillatorProblem(bool state_only) {
  OcpProblem p;
  p.stage = std::make_shared<Oscillator>(kOmega);
  p.x_lower = Eigen::Vector2d(-kInfinity, -kInfinity);
  p.x_upper = Eigen::Vector2d(kInfinity, kInfinity);
  p.u_lower = Eigen::VectorXd::Constant(1, -100.0);
  p.u_upper = Eigen::VectorXd::Constant(1, 100.0);
  p.x_initial = Eigen::Vector2d(0.0, 0.0);
  p.x_final = Eigen::Vector2d(std::nan(""), std::nan(""));
  p.integrand = {{3, 1.0}};
  p.path_constraints = {{2, -kInfinity, 1.0, state_only}};
  p.t_final_lower = p.t_final_upper = 1.5 * M_PI / kOmega;
  return p;
}

TEST(StepConstraints, AStateOnlyBoundHoldsWhereTheNodesDoNotLook) {
  // At the nodes only, the bound reads a/ω² <= 1 and the peak of 2a/ω² breaks it by 100 %; at
  // the 12 steps, one of which falls on ωt = π, it reads 2a/ω² <= 1 (to RK4's error, (ωh)^5/120
  // ≈ 1e-4 with ωh = π/8).
  for (const bool state_only : {false, true}) {
    MultipleShooting nlp(oscillatorProblem(state_only), {1, 12});
    GridTrajectory guess;
    guess.X = Eigen::MatrixXd::Zero(2, 2);
    guess.U = Eigen::MatrixXd::Zero(1, 1);
    guess.t_final = 1.5 * M_PI / kOmega;
    const SolverResult r = solveWithIpopt(nlp, nlp.pack(guess), IpoptOptions{});
    ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
    const double a = nlp.unpack(r.primal).U(0, 0);
    const double expected = state_only ? kOmega * kOmega / 2.0 : kOmega * kOmega;
    EXPECT_NEAR(a, expected, 2e-3 * expected) << (state_only ? "at every step" : "at the nodes only");
  }
}

TEST(StepConstraints, RowsAreTheConstraintAtTheRk4StepPoints) {
  // The NLP's rows for the inner steps, against an RK4 integration written out here.
  const int M = 5;
  OcpProblem p = oscillatorProblem(true);
  p.path_constraints = {{4, -3.0, 3.0, true}};  // p·v, nonlinear in the state
  MultipleShooting nlp(p, {2, M});
  GridTrajectory t;
  t.X = Eigen::MatrixXd(2, 3);
  t.X << 0.3, 0.5, -0.2,  //
      -0.4, 0.1, 0.6;
  t.U = Eigen::MatrixXd(1, 2);
  t.U << 1.7, -0.8;
  t.t_final = 1.5 * M_PI / kOmega;
  const Eigen::VectorXd w = nlp.pack(t);
  Eigen::VectorXd g(nlp.numConstraints());
  nlp.constraints(w, g);
  auto f = [&](const Eigen::Vector2d& x, double a) { return Eigen::Vector2d(x[1], a - kOmega * kOmega * x[0]); };
  const double h = t.t_final / (2 * M);
  std::vector<double> expected;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d x = t.X.col(k);
    const double a = t.U(0, k);
    for (int s = 1; s < M; ++s) {
      const Eigen::Vector2d k1 = f(x, a), k2 = f(x + 0.5 * h * k1, a), k3 = f(x + 0.5 * h * k2, a), k4 = f(x + h * k3, a);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      expected.push_back(x[0] * x[1]);
    }
  }
  // Each expected value appears among the rows, bounded by [-3, 3], once per inner step: 2·(M−1).
  Eigen::VectorXd gl(nlp.numConstraints()), gu(nlp.numConstraints()), wl(nlp.numVariables()), wu(nlp.numVariables());
  nlp.bounds(wl, wu, gl, gu);
  int matched = 0;
  for (double value : expected)
    for (int r = 0; r < g.size(); ++r)
      if (std::abs(g[r] - value) <= 1e-12 * (1.0 + std::abs(value)) && gl[r] == -3.0 && gu[r] == 3.0) {
        ++matched;
        break;
      }
  EXPECT_EQ(matched, 2 * (M - 1));
}

TEST(StepConstraints, JacobianAndHessianOfTheStepRowsMatchDifferences) {
  OcpProblem p = oscillatorProblem(true);
  p.path_constraints = {{4, -3.0, 3.0, true}, {2, -kInfinity, 1.0, true}};
  p.t_final_lower = 0.5;
  p.t_final_upper = 5.0;
  p.time_weight = 0.3;
  MultipleShooting nlp(p, {3, 4});
  std::mt19937 generator(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd w(nlp.numVariables());
  for (int i = 0; i < w.size(); ++i) w[i] = uniform(generator);
  nlp.setDuration(w, 1.7);
  Eigen::VectorXd lambda(nlp.numConstraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
  const Eigen::VectorXd scales = testing::gridScales(nlp, nlp.unpack(w));
  testing::DifferenceChecker first("gradient and Jacobian"), second("Hessian of the Lagrangian");
  testing::checkGradientAndJacobian(first, nlp, w, scales);
  testing::checkHessian(second, nlp, w, 0.9, lambda, scales);
  EXPECT_TRUE(first.notVacuous());
  EXPECT_TRUE(second.notVacuous());
}

TEST(StepConstraints, AFixedDurationFixesEveryCopyAndHasNoLinks) {
  // No interval can be integrated over a negative time, even in Ipopt's restoration phase.
  OcpProblem p = oscillatorProblem(true);
  MultipleShooting fixed(p, {4, 2});
  p.t_final_lower = 0.5;
  MultipleShooting free(p, {4, 2});
  EXPECT_EQ(free.numConstraints() - fixed.numConstraints(), 4 - 1);  // the links t_k − t_{k+1}
  Eigen::VectorXd wl(fixed.numVariables()), wu(fixed.numVariables()), gl(fixed.numConstraints()), gu(fixed.numConstraints());
  fixed.bounds(wl, wu, gl, gu);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(wl[fixed.timeIndex(k)], p.t_final_upper) << "copy " << k;
    EXPECT_EQ(wu[fixed.timeIndex(k)], p.t_final_upper) << "copy " << k;
  }
}

}  // namespace
}  // namespace atshift::ocp
