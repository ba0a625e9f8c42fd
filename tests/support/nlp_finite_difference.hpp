#pragma once
// Finite-difference checks of an Nlp's exact derivatives with the per-entry checker of
// finite_difference.hpp: the objective gradient and the constraint Jacobian (differences of
// [f; g]), and the Hessian of the Lagrangian (differences of the exact Lagrangian gradient).
// Shared by the OCP layer's tests and the shift problems' tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/nlp.hpp"
#include "support/finite_difference.hpp"

namespace atshift::testing {

inline Eigen::MatrixXd denseJacobian(ocp::Nlp& nlp, const Eigen::VectorXd& w) {
  Eigen::VectorXd values(nlp.jacobianRows().size());
  nlp.jacobianValues(w, values);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nlp.numConstraints(), nlp.numVariables());
  for (Eigen::Index k = 0; k < values.size(); ++k) J(nlp.jacobianRows()[k], nlp.jacobianCols()[k]) += values[k];
  return J;
}

/// Typical magnitude of each variable of a multiple-shooting NLP from a trajectory on its grid:
/// per state and per control the largest |value| over the grid (1 for a row that is all zero),
/// and t_final for every copy of the duration.
inline ocp::GridTrajectory gridScaleTrajectory(const ocp::GridTrajectory& trajectory) {
  const auto rowMax = [](const Eigen::MatrixXd& M) {
    Eigen::VectorXd m = M.cwiseAbs().rowwise().maxCoeff();
    for (Eigen::Index i = 0; i < m.size(); ++i)
      if (!(m[i] > 0.0)) m[i] = 1.0;
    return m;
  };
  ocp::GridTrajectory scale;
  scale.X = rowMax(trajectory.X).replicate(1, trajectory.X.cols());
  scale.U = rowMax(trajectory.U).replicate(1, trajectory.U.cols());
  scale.t_final = std::abs(trajectory.t_final) > 0.0 ? std::abs(trajectory.t_final) : 1.0;
  return scale;
}

inline Eigen::VectorXd gridScales(const ocp::MultipleShooting& nlp, const ocp::GridTrajectory& trajectory) {
  return nlp.pack(gridScaleTrajectory(trajectory));
}

/// The same for a multi-phase NLP, phase by phase.
inline Eigen::VectorXd gridScales(const ocp::MultiPhaseShooting& nlp, const std::vector<ocp::GridTrajectory>& trajectories) {
  std::vector<ocp::GridTrajectory> scales;
  for (const ocp::GridTrajectory& t : trajectories) scales.push_back(gridScaleTrajectory(t));
  return nlp.pack(scales);
}

/// Row 0: the objective against its gradient; rows 1..m: the constraints against the Jacobian.
inline void checkGradientAndJacobian(DifferenceChecker& checker, ocp::Nlp& nlp, const Eigen::VectorXd& w,
                                     const Eigen::VectorXd& scales) {
  const int n = nlp.numVariables(), m = nlp.numConstraints();
  Eigen::MatrixXd analytic(m + 1, n);
  Eigen::VectorXd grad(n);
  nlp.objectiveGradient(w, grad);
  analytic.row(0) = grad.transpose();
  analytic.bottomRows(m) = denseJacobian(nlp, w);
  Eigen::VectorXd g(m);
  checker.jacobian(
      "[f; g] (row 0 the objective)",
      [&](const Eigen::VectorXd& at) {
        Eigen::VectorXd values(m + 1);
        values[0] = nlp.objective(at);
        nlp.constraints(at, g);
        values.tail(m) = g;
        return values;
      },
      w, scales, analytic);
}

/// The lower-triangle Hessian of sigma·f + lambda'·g against differences of the exact
/// gradient sigma·∇f + J'λ (whose terms have the size |sigma·∇f| + |J|'|λ|).
inline void checkHessian(DifferenceChecker& checker, ocp::Nlp& nlp, const Eigen::VectorXd& w, double sigma,
                         const Eigen::VectorXd& lambda, const Eigen::VectorXd& scales) {
  const int n = nlp.numVariables();
  auto lagrangianGradient = [&](const Eigen::VectorXd& at) {
    Eigen::VectorXd grad(n);
    nlp.objectiveGradient(at, grad);
    return Eigen::VectorXd(sigma * grad + denseJacobian(nlp, at).transpose() * lambda);
  };
  Eigen::VectorXd hv(nlp.hessianRows().size());
  nlp.hessianValues(w, sigma, lambda, hv);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index k = 0; k < hv.size(); ++k) {
    const int r = nlp.hessianRows()[k], c = nlp.hessianCols()[k];
    ASSERT_GE(r, c) << "lower triangle only";
    H(r, c) += hv[k];
    if (r != c) H(c, r) += hv[k];
  }
  Eigen::VectorXd grad(n);
  nlp.objectiveGradient(w, grad);
  const Eigen::VectorXd terms = std::abs(sigma) * grad.cwiseAbs() + denseJacobian(nlp, w).cwiseAbs().transpose() * lambda.cwiseAbs();
  checker.jacobian("Hessian of the Lagrangian", lagrangianGradient, w, scales, H, terms);
}

/// The shift NLP's derivatives against central differences at `guess` perturbed so that every
/// term is active: states by a few per cent of their size, the fuel by 5 mg and the element
/// torques by 300 N·m; random multipliers. Steps relative to each state's and control's size over
/// the grid (x_flex ~ 0.01 beside w_e ~ 150 and tau ~ 1000).
template <class Generator>
void expectExactShiftNlpDerivatives(ocp::MultipleShooting& nlp, ocp::GridTrajectory guess, Generator& generator) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int k = 0; k < guess.X.cols(); ++k)
    for (int i = 0; i < guess.X.rows(); ++i) guess.X(i, k) *= 1.0 + 0.02 * uniform(generator);
  for (int k = 0; k < guess.U.cols(); ++k)
    for (int i = 0; i < guess.U.rows(); ++i) guess.U(i, k) += (i == 0 ? 5.0 : 300.0) * uniform(generator);
  const Eigen::VectorXd w = nlp.pack(guess);
  Eigen::VectorXd lambda(nlp.numConstraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
  const Eigen::VectorXd scales = gridScales(nlp, guess);
  DifferenceChecker first("gradient and Jacobian"), second("Hessian of the Lagrangian");
  checkGradientAndJacobian(first, nlp, w, scales);
  checkHessian(second, nlp, w, 0.7, lambda, scales);
  EXPECT_TRUE(first.notVacuous());
  EXPECT_TRUE(second.notVacuous());
}

}  // namespace atshift::testing
